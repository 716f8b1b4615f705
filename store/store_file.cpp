#include "store/store_file.h"

#include <fcntl.h>
#include <sys/file.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <stdexcept>

#include "store/statement.h"

namespace swarmgrid::store_file {

[[noreturn]] void refuse(const std::string& sentence) {
  throw std::invalid_argument(sentence);
}

// Inside a catch block of the open functions: an SQLite failure caused by a damaged file
// (corrupt pages, a truncated or foreign format) becomes a sentence for the user instead of an
// internal error; anything else is rethrown as it is.
[[noreturn]] void rethrow_if_damaged(sqlite3* db, const std::string& path) {
  try {
    throw;
  } catch (const std::runtime_error& e) {
    // By the message too: a rolled-back transaction has reset the connection's error code.
    const std::string what = e.what();
    for (int code : {SQLITE_CORRUPT, SQLITE_NOTADB}) {
      const bool now = db != nullptr && (sqlite3_errcode(db) & 0xff) == code;
      if (now || what.find(sqlite3_errstr(code)) != std::string::npos) {
        refuse(path + " is damaged (SQLite: " + sqlite3_errstr(code) +
               "); restore it from a copy or use another --db file.");
      }
    }
    throw;
  }
}

// `path` as the path of a file: URI ('%', '?' and '#' escaped; relative paths stay relative).
std::string uri_path(const std::string& path) {
  std::string out;
  for (const char c : path) {
    if (c == '%' || c == '?' || c == '#') {
      char buffer[4];
      std::snprintf(buffer, sizeof buffer, "%%%02X", static_cast<unsigned char>(c));
      out += buffer;
    } else {
      out += c;
    }
  }
  return out;
}

bool file_exists(const std::string& path, struct stat* st) {
  return ::stat(path.c_str(), st) == 0;
}

// Checks a path before SQLite touches it, so that a refusal never modifies the file.
// Returns true when the file exists with content.
bool check_path(const std::string& path, bool writable, bool may_create) {
  if (path.empty()) refuse("the database path is empty.");
  struct stat st {};
  if (!file_exists(path, &st)) {
    if (!may_create) refuse(path + " does not exist.");
    const std::filesystem::path parent =
        std::filesystem::absolute(std::filesystem::path(path)).parent_path();
    std::error_code ec;
    if (!std::filesystem::is_directory(parent, ec)) {
      refuse("cannot create database " + path + ": directory " + parent.string() +
             " does not exist.");
    }
    if (::access(parent.c_str(), W_OK | X_OK) != 0) {
      refuse("cannot create database " + path + ": directory " + parent.string() +
             " is not writable.");
    }
    return false;
  }
  if (S_ISDIR(st.st_mode)) refuse(path + " is a directory, not a database file.");
  if (!S_ISREG(st.st_mode)) refuse(path + " is not a regular file.");
  if (::access(path.c_str(), writable ? (R_OK | W_OK) : R_OK) != 0) {
    refuse(path + " is not " + (writable ? "writable" : "readable") + ": " + std::strerror(errno) +
           ".");
  }
  if (st.st_size == 0) return false;
  char header[16] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(header, sizeof header);
  if (in.gcount() != 16 || std::memcmp(header, "SQLite format 3", 16) != 0) {
    refuse(path + " is not a swarmgrid database (it is not an SQLite file).");
  }
  return true;
}

// SQLite's files beside a WAL database: PATH-wal (the write-ahead log) and PATH-shm (its index).
// One a writer cannot write (or a reader read) breaks the open with SQLite's "readonly" or
// "cannot open" code; say which file, and the fix, before SQLite sees them.
void check_side_files(const std::string& path, bool writable) {
  for (const char* suffix : {"-shm", "-wal"}) {
    const std::string side = path + suffix;
    struct stat st {};
    if (!file_exists(side, &st)) continue;
    const bool shm = std::string(suffix) == "-shm";
    // A reader copes with a read-only -shm (SQLite reads it as such); a writer cannot.
    if (::access(side.c_str(), writable ? (R_OK | W_OK) : R_OK) == 0) continue;
    refuse(side + " is not " + (writable ? "writable" : "readable") + " by this user (" +
           std::strerror(errno) + "): it is SQLite's " +
           (shm ? "index of the write-ahead log; while no swarmgrid process uses " + path +
                      ", remove it (SQLite rebuilds it) or make it writable."
                : "write-ahead log and may hold results; make it readable and writable by "
                  "this user (chmod or chown) while no swarmgrid process uses " +
                      path + "."));
  }
  const std::filesystem::path parent =
      std::filesystem::absolute(std::filesystem::path(path)).parent_path();
  if (writable && ::access(parent.c_str(), W_OK | X_OK) != 0) {
    refuse("cannot write to " + path + ": its folder " + parent.string() +
           " is not writable by this user (" + std::strerror(errno) +
           "), and SQLite keeps its write-ahead log beside the file; make the folder writable or "
           "move the database.");
  }
}

// A read-only open of a WAL database needs PATH-shm, which SQLite creates in the folder. In a
// folder this user cannot write, with no -shm there: without a log to read (no -wal, or an
// empty one) the file alone is the whole database and is opened immutable; a log with content
// cannot be read, and the sentence says how to get at it. Returns whether to open immutable.
bool read_only_folder_needs_immutable(const std::string& path) {
  const std::filesystem::path parent =
      std::filesystem::absolute(std::filesystem::path(path)).parent_path();
  if (::access(parent.c_str(), W_OK) == 0) return false;
  struct stat st {};
  if (file_exists(path + "-shm", &st)) return false;
  char header[20] = {};
  std::ifstream in(path, std::ios::binary);
  in.read(header, sizeof header);
  if (in.gcount() != 20 || header[18] != 2) return false;  // not WAL: nothing to create
  if (file_exists(path + "-wal", &st) && st.st_size > 0) {
    refuse(path + " has unmerged results in " + path + "-wal, which SQLite can read only with " +
           path + "-shm beside it, and the folder " + parent.string() +
           " is not writable by this user: run any swarmgrid command on it once as a user who "
           "can write the folder, or copy the three files to a writable folder.");
  }
  return true;
}

// A reader leaves the folder as it found it. SQLite's read-only connection creates PATH-wal and
// PATH-shm and never removes them; they go again when this reader made them, the log is empty
// and no writer holds the lock (writers take it before SQLite opens the file, and cannot take
// it while this holds it).
void remove_readers_side_files(const std::string& path) {
  struct stat st {};
  if (!file_exists(path + "-wal", &st) || st.st_size != 0) return;
  const int fd = ::open(path.c_str(), O_RDONLY | O_CLOEXEC);
  if (fd < 0) return;
  if (::flock(fd, LOCK_EX | LOCK_NB) == 0) {
    ::unlink((path + "-wal").c_str());
    ::unlink((path + "-shm").c_str());
  }
  ::close(fd);
}

}  // namespace swarmgrid::store_file
