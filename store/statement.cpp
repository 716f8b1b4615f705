#include "store/statement.h"

#include <utility>

namespace swarmgrid::store_sql {

std::string quote_ident(const std::string& name) {
  return "\"" + name + "\"";
}

void fail(sqlite3* db, const std::string& what) {
  throw std::runtime_error("SQLite error while " + what + ": " +
                           (db ? sqlite3_errmsg(db) : "out of memory") + ".");
}

void exec(sqlite3* db, const std::string& sql) {
  char* message = nullptr;
  if (sqlite3_exec(db, sql.c_str(), nullptr, nullptr, &message) != SQLITE_OK) {
    std::string text = message ? message : sqlite3_errmsg(db);
    sqlite3_free(message);
    throw std::runtime_error("SQLite error: " + text + " (in: " + sql.substr(0, 80) + ").");
  }
}

Statement::Statement(sqlite3* db, const std::string& sql) : db_(db) {
  if (sqlite3_prepare_v2(db, sql.c_str(), -1, &stmt_, nullptr) != SQLITE_OK) {
    fail(db, "preparing \"" + sql.substr(0, 60) + "\"");
  }
}

Statement& Statement::operator=(Statement&& o) noexcept {
  std::swap(db_, o.db_);
  std::swap(stmt_, o.stmt_);
  return *this;
}

Statement& Statement::bind(int i, int64_t v) {
  check(sqlite3_bind_int64(stmt_, i, v));
  return *this;
}

Statement& Statement::bind(int i, double v) {
  check(sqlite3_bind_double(stmt_, i, v));
  return *this;
}

Statement& Statement::bind(int i, const std::string& v) {
  check(sqlite3_bind_text(stmt_, i, v.data(), static_cast<int>(v.size()), SQLITE_TRANSIENT));
  return *this;
}

Statement& Statement::bind_null(int i) {
  check(sqlite3_bind_null(stmt_, i));
  return *this;
}

bool Statement::step() {
  const int rc = sqlite3_step(stmt_);
  if (rc == SQLITE_ROW) return true;
  if (rc == SQLITE_DONE) return false;
  const std::string message = sqlite3_errmsg(db_);
  sqlite3_reset(stmt_);
  throw std::runtime_error("SQLite error: " + message + ".");
}

void Statement::run() {
  while (step()) {
  }
  reset();
}

void Statement::reset() {
  sqlite3_reset(stmt_);
  sqlite3_clear_bindings(stmt_);
}

std::string Statement::col_text(int i) const {
  const auto* p = sqlite3_column_text(stmt_, i);
  return p ? std::string(reinterpret_cast<const char*>(p),
                         static_cast<size_t>(sqlite3_column_bytes(stmt_, i)))
           : std::string();
}

void Statement::check(int rc) {
  if (rc != SQLITE_OK) fail(db_, "binding a value");
}

int64_t pragma_int(sqlite3* db, const char* name) {
  Statement s(db, std::string("PRAGMA ") + name);
  const int64_t v = s.step() ? s.col_int(0) : 0;
  s.reset();
  return v;
}

}  // namespace swarmgrid::store_sql
