#pragma once

// Real processes for the service tests: the built `swarmgrid` binary started with fork/exec,
// its stdout and stderr in a log file, signals, and waits that never hang (a process that
// outlives its timeout is killed and reported).

#include <sys/types.h>

#include <chrono>
#include <filesystem>
#include <functional>
#include <string>
#include <vector>

namespace swarmgrid::test {

using namespace std::chrono_literals;

class Process {
 public:
  Process() = default;
  // Starts `swarmgrid args...` with both output streams appended to `log`, or stdout to `log`
  // and stderr to `err_log` when one is given.
  Process(const std::vector<std::string>& args, const std::filesystem::path& log,
          const std::filesystem::path& err_log = {});
  Process(Process&& other) noexcept;
  Process& operator=(Process&& other) noexcept;
  Process(const Process&) = delete;
  ~Process();  // SIGKILLs a process still running

  pid_t pid() const { return pid_; }
  void signal(int sig) const;
  // The exit code (128 + N after signal N), or -1 on timeout (the process is then killed).
  int wait(std::chrono::milliseconds timeout = 60s);
  bool running();
  std::string log() const;

 private:
  pid_t pid_ = -1;
  int status_ = -1;
  bool reaped_ = false;
  std::filesystem::path log_;
};

// Runs `swarmgrid args...` to its end and returns its exit code (-1 on timeout); output in log.
int run_swarmgrid(const std::vector<std::string>& args, const std::filesystem::path& log,
                  std::chrono::milliseconds timeout = 60s);

// What a command printed, each stream on its own.
struct Captured {
  int exit_code = -1;  // as Process::wait
  std::string out, err;
};
// Runs `swarmgrid args...` to its end with stdout and stderr captured through files in `dir`.
Captured run_captured(const std::vector<std::string>& args, const std::filesystem::path& dir,
                      std::chrono::milliseconds timeout = 120s);

std::string read_file(const std::filesystem::path& path);
void write_file(const std::filesystem::path& path, const std::string& text);
// Polls `condition` every 20 ms until true (returns true) or the timeout passes (false).
bool eventually(const std::function<bool()>& condition, std::chrono::milliseconds timeout = 30s);
// Occurrences of `needle` in `text`.
int count_of(const std::string& text, const std::string& needle);

// A fresh directory under the system temp dir, removed at destruction.
class TempDir {
 public:
  TempDir();
  ~TempDir();
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }
  std::string file(const std::string& name) const { return (path_ / name).string(); }

 private:
  std::filesystem::path path_;
};

// A TCP port on 127.0.0.1 that nothing listened on a moment ago.
int free_tcp_port();

}  // namespace swarmgrid::test
