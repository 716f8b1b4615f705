#pragma once

// `swarmgrid` runs with what process.h does not offer: a resource limit, a
// dropped uid, a working directory.

#include <filesystem>
#include <string>
#include <vector>

namespace swarmgrid::test {

// What one `swarmgrid` invocation did.
struct Outcome {
  int code = -1;       // exit status, 128 + N after signal N, -1 when killed after the timeout
  std::string output;  // stdout and stderr together
};

struct Limits {
  long long file_size = -1;   // RLIMIT_FSIZE in bytes (SIGXFSZ ignored), -1: none
  bool as_nobody = false;     // when root, drop to uid/gid 65534 so that file modes apply
  std::filesystem::path cwd;  // working directory; empty: inherited
  int timeout_s = 120;
};

// Runs `swarmgrid args...` to its end, both streams into `log` (replaced), and returns it.
Outcome run_limited(const std::vector<std::string>& args, const std::filesystem::path& log,
                    const Limits& limits = {});

}  // namespace swarmgrid::test
