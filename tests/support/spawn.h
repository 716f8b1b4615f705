#pragma once

// `swarmgrid` runs with what process.h does not offer: a resource limit, a
// dropped uid, a working directory, another copy of the binary.

#include <filesystem>
#include <string>
#include <vector>

namespace swarmgrid::test {

// What one `swarmgrid` invocation did.
struct Outcome {
  int code = -1;       // exit status, 128 + N after signal N, -1 when killed after the timeout
  std::string output;  // stdout and stderr together
};

// as_nobody: when root, the command runs as uid/gid 65534 so that file modes apply. It then
// runs a copy of the build's binary that nobody can start (unless `exe` names another), and
// exits 124 with a sentence naming the path when its working directory or an absolute path
// among its arguments (or, for a file still to be made, its folder) is out of nobody's reach:
// such files belong in a SharedDir.
struct Limits {
  long long file_size = -1;   // RLIMIT_FSIZE in bytes (SIGXFSZ ignored), -1: none
  bool as_nobody = false;     // see above
  std::filesystem::path cwd;  // working directory; empty: inherited
  std::filesystem::path exe;  // the binary to run; empty: the build's (SWARMGRID_EXE)
  int timeout_s = 120;
};

// A directory every user can enter, for what a command run as nobody must reach: directly
// under /tmp (searchable by all on every Linux system), never under TMPDIR or the build tree,
// which may sit in root's home or a `mktemp -d` folder (0700). Mode 0777; removed at
// destruction.
class SharedDir {
 public:
  SharedDir();
  ~SharedDir();
  SharedDir(const SharedDir&) = delete;
  SharedDir& operator=(const SharedDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

// Copies the binary `exe` into `dir` (mode 0755) and returns the copy's path, for a run as nobody,
// who may not be able to reach the build tree (run_limited does this itself for the build's).
std::filesystem::path copy_binary(const std::filesystem::path& exe,
                                  const std::filesystem::path& dir);

// Runs `swarmgrid args...` to its end, both streams into `log` (replaced), and returns it.
Outcome run_limited(const std::vector<std::string>& args, const std::filesystem::path& log,
                    const Limits& limits = {});

}  // namespace swarmgrid::test
