#pragma once

// The store's file as the operating system sees it, before and after SQLite opens it: path
// checks that refuse without touching the file, SQLite's side files (-wal, -shm), the
// immutable open of a read-only folder, and damaged files turned into sentences. Internal to
// store/ (store/store_file.cpp says why each check is made).

#include <sys/stat.h>

#include <string>

struct sqlite3;

namespace swarmgrid::store_file {

// Every user-caused failure is one of these: an std::invalid_argument holding the sentence.
[[noreturn]] void refuse(const std::string& sentence);
// Inside a catch block: a damaged file (corrupt, truncated, foreign) becomes a sentence;
// anything else is rethrown as it is.
[[noreturn]] void rethrow_if_damaged(sqlite3* db, const std::string& path);
// `path` for an SQLite file: URI ('%', '?' and '#' escaped).
std::string uri_path(const std::string& path);
// stat(2) of `path` into `st`; false when it does not exist.
bool file_exists(const std::string& path, struct stat* st);
// Refuses a path that cannot be (or must not be) opened; true when the file exists with content.
bool check_path(const std::string& path, bool writable, bool may_create);
// Refuses -wal / -shm files this process cannot use, naming the file and the fix.
void check_side_files(const std::string& path, bool writable);
// Whether a read-only open must be immutable (a WAL database in a folder this user cannot write).
bool read_only_folder_needs_immutable(const std::string& path);
// Removes the -wal / -shm a reader made, when the log is empty and no writer holds the file.
void remove_readers_side_files(const std::string& path);

}  // namespace swarmgrid::store_file
