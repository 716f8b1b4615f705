#include "spawn.h"

#include <fcntl.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <random>
#include <stdexcept>

#include "process.h"

namespace swarmgrid::test {

namespace {

// The build's binary as nobody can start it: one copy per test process, in a SharedDir, since
// the build tree may sit under a folder only its owner can enter (a clone in root's home or in
// a `mktemp -d` folder).
const std::filesystem::path& shared_binary() {
  static const SharedDir dir;
  static const std::filesystem::path exe = copy_binary(SWARMGRID_EXE, dir.path());
  return exe;
}

// A path a run as nobody must reach, and whether it must also enter it (a folder).
struct Reach {
  std::string path;
  bool enter = false;
};

// The paths a run as nobody must reach: its working directory and every absolute argument,
// each as its deepest part that exists now (a file it will create needs its folder).
std::vector<Reach> paths_to_reach(const std::vector<std::string>& args,
                                  const std::filesystem::path& cwd) {
  std::vector<Reach> out;
  std::vector<std::filesystem::path> candidates;
  if (!cwd.empty()) candidates.push_back(cwd);
  for (const std::string& a : args) {
    if (!a.empty() && a[0] == '/') candidates.push_back(a);
  }
  for (std::filesystem::path p : candidates) {
    std::error_code ec;
    while (!std::filesystem::exists(p, ec) && p.has_parent_path() && p != p.parent_path()) {
      p = p.parent_path();
    }
    out.push_back({p.string(), std::filesystem::is_directory(p, ec)});
  }
  return out;
}

}  // namespace

Outcome run_limited(const std::vector<std::string>& args, const std::filesystem::path& log,
                    const Limits& limits) {
  std::filesystem::remove(log);
  const bool drop = limits.as_nobody && ::geteuid() == 0;
  // Whatever runs as another user gets a binary it can start; a test that names its own
  // binary (limits.exe) keeps it, to test that case.
  const std::filesystem::path exe = !limits.exe.empty() ? limits.exe
                                    : drop              ? shared_binary()
                                                        : std::filesystem::path(SWARMGRID_EXE);
  const std::vector<Reach> reach = drop ? paths_to_reach(args, limits.cwd) : std::vector<Reach>{};
  std::vector<std::string> argv_storage = {exe.string()};
  argv_storage.insert(argv_storage.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (std::string& a : argv_storage) argv.push_back(a.data());
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int fd = ::open(log.c_str(), O_WRONLY | O_CREAT | O_APPEND, 0666);
    if (fd >= 0) {
      ::dup2(fd, 1);
      ::dup2(fd, 2);
      ::close(fd);
    }
    const int null_in = ::open("/dev/null", O_RDONLY);
    if (null_in >= 0) ::dup2(null_in, 0);
    if (!limits.cwd.empty() && ::chdir(limits.cwd.c_str()) != 0) ::_exit(125);
    if (limits.file_size >= 0) {
      ::signal(SIGXFSZ, SIG_IGN);  // an ignored disposition survives exec: writes get EFBIG
      const rlimit rl{static_cast<rlim_t>(limits.file_size), static_cast<rlim_t>(limits.file_size)};
      ::setrlimit(RLIMIT_FSIZE, &rl);
    }
    if (drop) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(126);
      // A file nobody cannot reach is the test's mistake, not the product's: say which (in the
      // log the test prints) rather than let the command fail for a reason it never sees.
      for (const Reach& r : reach) {
        if (::access(r.path.c_str(), r.enter ? X_OK : F_OK) == 0) continue;
        const std::string why = "run_limited: nobody cannot reach " + r.path +
                                ": put what a run as nobody reads or writes in a SharedDir\n";
        if (::write(2, why.data(), why.size()) < 0) ::_exit(124);
        ::_exit(124);
      }
    }
    ::execv(argv[0], argv.data());
    ::_exit(127);
  }
  Outcome out;
  int status = 0;
  const int polls = limits.timeout_s * 100;
  for (int i = 0; i < polls; ++i) {
    if (::waitpid(pid, &status, WNOHANG) == pid) {
      out.code = WIFEXITED(status) ? WEXITSTATUS(status) : 128 + WTERMSIG(status);
      break;
    }
    ::usleep(10000);
  }
  if (out.code == -1) {
    ::kill(pid, SIGKILL);
    ::waitpid(pid, &status, 0);
  }
  out.output = read_file(log);
  return out;
}

SharedDir::SharedDir() {
  std::random_device rd;
  for (int i = 0; i < 100; ++i) {
    const std::filesystem::path candidate = "/tmp/swarmgrid-shared-" + std::to_string(::getpid()) +
                                            "-" + std::to_string(rd() % 1000000);
    if (std::filesystem::create_directory(candidate)) {
      path_ = candidate;
      std::filesystem::permissions(path_, std::filesystem::perms::all);
      return;
    }
  }
  throw std::runtime_error("cannot create a directory under /tmp");
}

SharedDir::~SharedDir() {
  std::error_code ec;
  if (std::getenv("SWARMGRID_KEEP_TEST_DIRS") == nullptr) std::filesystem::remove_all(path_, ec);
}

std::filesystem::path copy_binary(const std::filesystem::path& exe,
                                  const std::filesystem::path& dir) {
  const auto copy = dir / exe.filename();
  std::filesystem::copy_file(exe, copy, std::filesystem::copy_options::overwrite_existing);
  using std::filesystem::perms;
  std::filesystem::permissions(copy, perms::owner_all | perms::group_read | perms::group_exec |
                                         perms::others_read | perms::others_exec);
  return copy;
}

}  // namespace swarmgrid::test
