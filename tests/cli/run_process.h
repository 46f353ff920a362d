#pragma once
// Runs a program as a user would from a shell and collects what it did: exit
// status (or the signal that killed it), standard output and standard error.
// Used by the host test suites, which run the real binaries.
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <csignal>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <optional>
#include <sstream>
#include <string>
#include <vector>

#include "scratch_folder.h"

namespace skinning::test {

struct ProcessResult {
  int exitCode = -1;  // -1 when killed by a signal
  int signal = 0;     // the signal that killed it, else 0
  std::string out, err;
  bool crashed() const { return signal != 0; }
  std::string describe() const {
    std::ostringstream s;
    s << (signal ? "killed by signal " + std::to_string(signal) : "exit " + std::to_string(exitCode))
      << "\n--- stdout:\n"
      << out.substr(0, 3000) << "\n--- stderr:\n"
      << err.substr(0, 3000);
    return s.str();
  }
};

struct ProcessOptions {
  std::map<std::string, std::optional<std::string>> environment;  // nullopt: unset
  std::optional<rlim_t> fileSizeLimitBytes;                       // ulimit -f
  std::optional<rlim_t> addressSpaceLimitBytes;                   // ulimit -v
  std::filesystem::path workingDirectory;                         // empty: inherit
};

inline ProcessResult runProcess(const std::vector<std::string>& argv, const ProcessOptions& options = {}) {
  const ScratchFolder capture("run");  // the child's standard output and error
  const std::string outPath = (capture / "out").string(), errPath = (capture / "err").string();
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (!std::freopen(outPath.c_str(), "w", stdout) || !std::freopen(errPath.c_str(), "w", stderr)) ::_exit(126);
    for (const auto& [name, value] : options.environment) {
      if (value)
        ::setenv(name.c_str(), value->c_str(), 1);
      else
        ::unsetenv(name.c_str());
    }
    if (options.fileSizeLimitBytes) {
      const rlimit limit{*options.fileSizeLimitBytes, *options.fileSizeLimitBytes};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    if (options.addressSpaceLimitBytes) {
      const rlimit limit{*options.addressSpaceLimitBytes, *options.addressSpaceLimitBytes};
      ::setrlimit(RLIMIT_AS, &limit);
    }
    std::signal(SIGXFSZ, SIG_DFL);  // as in a shell: the program must handle it itself
    if (!options.workingDirectory.empty() && ::chdir(options.workingDirectory.c_str()) != 0) ::_exit(126);
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    ::execv(args[0], args.data());
    ::_exit(127);
  }
  ProcessResult result;
  int status = 0;
  ::waitpid(pid, &status, 0);
  if (WIFEXITED(status)) result.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) result.signal = WTERMSIG(status);
  auto slurp = [](const std::string& path) {
    std::ifstream in(path, std::ios::binary);
    std::ostringstream s;
    s << in.rdbuf();
    return s.str();
  };
  result.out = slurp(outPath);
  result.err = slurp(errPath);
  return result;
}

}  // namespace skinning::test
