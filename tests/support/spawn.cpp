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

Outcome run_limited(const std::vector<std::string>& args, const std::filesystem::path& log,
                    const Limits& limits) {
  std::filesystem::remove(log);
  std::vector<std::string> argv_storage = {limits.exe.empty() ? SWARMGRID_EXE
                                                              : limits.exe.string()};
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
    if (limits.as_nobody && ::geteuid() == 0) {
      if (::setgid(65534) != 0 || ::setuid(65534) != 0) ::_exit(126);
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
