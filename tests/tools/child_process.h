// Test helper: running the balins executable as a child process.
#pragma once

#include <catch2/catch.hpp>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

namespace balins::test {

// A command line through the shell (for redirections and pipes); its exit
// status as std::system returns it.
inline int runShell(const std::string& command) { return std::system(command.c_str()); }

// The balins executable, quoted for such a command line.
inline std::string balinsExecutable() { return std::string("'") + BALINS_EXECUTABLE + "'"; }

// Starts argv[0] with its arguments; stdout goes to /dev/null, stderr to
// stderr_path ("" for /dev/null).
inline pid_t startChild(const std::vector<std::string>& args, const std::string& stderr_path = "") {
  std::vector<char*> argv;
  for (const std::string& a : args) argv.push_back(const_cast<char*>(a.c_str()));
  argv.push_back(nullptr);
  const pid_t pid = ::fork();
  REQUIRE(pid >= 0);
  if (pid == 0) {
    if (!std::freopen("/dev/null", "w", stdout) ||
        !std::freopen(stderr_path.empty() ? "/dev/null" : stderr_path.c_str(), "w", stderr)) {
      std::_Exit(126);
    }
    ::execv(argv[0], argv.data());
    std::_Exit(127);
  }
  return pid;
}

// The raw wait status of the child.
inline int waitStatus(pid_t pid) {
  int status = 0;
  REQUIRE(::waitpid(pid, &status, 0) == pid);
  return status;
}

// The exit code; the child must have exited (not been killed by a signal).
inline int exitStatus(pid_t pid) {
  const int status = waitStatus(pid);
  INFO("wait status " << status << (WIFSIGNALED(status) ? " (killed by a signal)" : ""));
  REQUIRE(WIFEXITED(status));
  return WEXITSTATUS(status);
}

inline int runChild(const std::vector<std::string>& args, const std::string& stderr_path = "") {
  return exitStatus(startChild(args, stderr_path));
}

}  // namespace balins::test
