#pragma once

// Reading (and, for fault tests, writing) a store file with plain SQL, independently of
// store/: what the tests compare the product against. Every value comes back as text
// (NULL as ""); a statement SQLite refuses throws std::runtime_error naming it.

#include <sqlite3.h>

#include <cstdint>
#include <filesystem>
#include <stdexcept>
#include <string>
#include <vector>

namespace swarmgrid::test {

class SqlFile {
 public:
  explicit SqlFile(const std::filesystem::path& path, bool writable = false) {
    const int flags = writable ? SQLITE_OPEN_READWRITE | SQLITE_OPEN_CREATE : SQLITE_OPEN_READONLY;
    if (sqlite3_open_v2(path.c_str(), &db_, flags, nullptr) != SQLITE_OK) {
      const std::string why = sqlite3_errmsg(db_);
      sqlite3_close(db_);
      throw std::runtime_error("cannot open " + path.string() + ": " + why);
    }
    sqlite3_busy_timeout(db_, 5000);  // a coordinator may be committing right now
  }
  ~SqlFile() { sqlite3_close(db_); }
  SqlFile(const SqlFile&) = delete;
  SqlFile& operator=(const SqlFile&) = delete;

  sqlite3* get() const { return db_; }

  std::vector<std::vector<std::string>> rows(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      throw std::runtime_error(sql + ": " + sqlite3_errmsg(db_));
    }
    std::vector<std::vector<std::string>> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::vector<std::string> row;
      for (int i = 0; i < sqlite3_column_count(st); ++i) {
        const auto* text = sqlite3_column_text(st, i);
        row.emplace_back(text ? reinterpret_cast<const char*>(text) : "");
      }
      out.push_back(std::move(row));
    }
    sqlite3_finalize(st);
    return out;
  }

  // Every column as the double SQLite stores (a REAL is read back with every bit; the text of
  // rows() rounds it to 15 digits). NULL and text columns give 0.
  std::vector<std::vector<double>> reals(const std::string& sql) const {
    sqlite3_stmt* st = nullptr;
    if (sqlite3_prepare_v2(db_, sql.c_str(), -1, &st, nullptr) != SQLITE_OK) {
      throw std::runtime_error(sql + ": " + sqlite3_errmsg(db_));
    }
    std::vector<std::vector<double>> out;
    while (sqlite3_step(st) == SQLITE_ROW) {
      std::vector<double> row;
      for (int i = 0; i < sqlite3_column_count(st); ++i)
        row.push_back(sqlite3_column_double(st, i));
      out.push_back(std::move(row));
    }
    sqlite3_finalize(st);
    return out;
  }

  // The first column of the first row as an integer; -1 when there is no row.
  int64_t scalar(const std::string& sql) const {
    const auto r = rows(sql);
    if (r.empty() || r[0].empty() || r[0][0].empty()) return -1;
    return std::stoll(r[0][0]);
  }

  void exec(const std::string& sql) {
    char* error = nullptr;
    if (sqlite3_exec(db_, sql.c_str(), nullptr, nullptr, &error) != SQLITE_OK) {
      const std::string why = error ? error : "";
      sqlite3_free(error);
      throw std::runtime_error(sql + ": " + why);
    }
  }

 private:
  sqlite3* db_ = nullptr;
};

}  // namespace swarmgrid::test
