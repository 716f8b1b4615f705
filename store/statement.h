#pragma once

// The store's one SQLite statement wrapper, with exec() and a transaction guard. Only the
// store's own .cpp files include this header (it is the folder's single <sqlite3.h>).

#include <sqlite3.h>

#include <cstdint>
#include <stdexcept>
#include <string>

namespace swarmgrid::store_sql {

// Throws std::runtime_error "SQLite error while <what>: <message>.".
[[noreturn]] void fail(sqlite3* db, const std::string& what);
// Runs SQL without results (several statements allowed); throws std::runtime_error naming it.
void exec(sqlite3* db, const std::string& sql);

// A column name in double quotes (axis columns are named after user axes).
std::string quote_ident(const std::string& name);

// A prepared statement; reset after each use so it can be cached.
class Statement {
 public:
  Statement() = default;
  Statement(sqlite3* db, const std::string& sql);
  Statement(const Statement&) = delete;
  Statement& operator=(const Statement&) = delete;
  Statement(Statement&& o) noexcept : db_(o.db_), stmt_(o.stmt_) { o.stmt_ = nullptr; }
  Statement& operator=(Statement&& o) noexcept;
  ~Statement() { sqlite3_finalize(stmt_); }

  Statement& bind(int i, int64_t v);
  Statement& bind(int i, int v) { return bind(i, static_cast<int64_t>(v)); }
  Statement& bind(int i, double v);
  Statement& bind(int i, const std::string& v);
  Statement& bind_null(int i);
  // True while there is a row; false when done. Throws on error.
  bool step();
  // Steps to the end, then resets.
  void run();
  void reset();

  int64_t col_int(int i) const { return sqlite3_column_int64(stmt_, i); }
  double col_double(int i) const { return sqlite3_column_double(stmt_, i); }
  bool col_null(int i) const { return sqlite3_column_type(stmt_, i) == SQLITE_NULL; }
  std::string col_text(int i) const;

 private:
  void check(int rc);
  sqlite3* db_ = nullptr;
  sqlite3_stmt* stmt_ = nullptr;
};

// BEGIN IMMEDIATE on construction; rolls back unless commit() was called.
class Transaction {
 public:
  explicit Transaction(sqlite3* db) : db_(db) { exec(db_, "BEGIN IMMEDIATE"); }
  void commit() {
    exec(db_, "COMMIT");
    done_ = true;
  }
  ~Transaction() {
    if (!done_) sqlite3_exec(db_, "ROLLBACK", nullptr, nullptr, nullptr);
  }
  Transaction(const Transaction&) = delete;
  Transaction& operator=(const Transaction&) = delete;

 private:
  sqlite3* db_;
  bool done_ = false;
};

// The integer a PRAGMA returns (0 when it returns no row).
int64_t pragma_int(sqlite3* db, const char* name);

}  // namespace swarmgrid::store_sql
