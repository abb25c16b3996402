// Running the vkdemo binary under faults: a file-size limit (every write past it fails with
// EFBIG, as on a full disk), a preloaded shim, a time limit, a signal once a file appears.
#pragma once
#include <gtest/gtest.h>

#include <algorithm>
#include <chrono>
#include <csignal>
#include <cstring>
#include <fcntl.h>
#include <filesystem>
#include <fstream>
#include <functional>
#include <string>
#include <sys/resource.h>
#include <sys/wait.h>
#include <thread>
#include <unistd.h>
#include <vector>

namespace vkdemo::test {

struct Faults {
  long fileSizeLimit = -1;                 // bytes; -1: none
  std::vector<std::string> env;            // NAME=VALUE added to the environment
  double timeoutSeconds = 120;             // then SIGKILL, and the result says so
  // Called about every millisecond with the child's pid until it returns true (e.g. once a
  // temporary file exists and a signal was sent).
  std::function<bool(pid_t)> watch;
  std::string cwd; // the folder to run in; empty: the test's own
};

struct FaultRun {
  int exitCode = -1;   // -1 when it died of a signal
  int signal = 0;      // the signal it died of
  bool timedOut = false;
  std::string out, err;
  std::vector<std::string> errLines() const {
    std::vector<std::string> lines;
    size_t start = 0;
    while (start < err.size()) {
      size_t nl = err.find('\n', start);
      if (nl == std::string::npos) nl = err.size();
      lines.push_back(err.substr(start, nl - start));
      start = nl + 1;
    }
    return lines;
  }
};

inline std::string readWhole(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
}

// Runs VKDEMO_BINARY with `args` in a child of our own (no shell). stdout and stderr come
// through pipes, which no file-size limit applies to, read until every holder (a watchdog the
// child forked too) has closed them.
inline FaultRun runVkdemoWith(const std::vector<std::string>& args, const Faults& faults = {}) {
  int outPipe[2], errPipe[2];
  EXPECT_EQ(::pipe(outPipe), 0);
  EXPECT_EQ(::pipe(errPipe), 0);
  std::vector<std::string> argvStrings = {VKDEMO_BINARY};
  argvStrings.insert(argvStrings.end(), args.begin(), args.end());
  std::vector<char*> argv;
  for (auto& a : argvStrings) argv.push_back(a.data());
  argv.push_back(nullptr);
  std::vector<std::string> envStrings;
  for (char** e = environ; *e; ++e) envStrings.push_back(*e);
  for (const std::string& add : faults.env) {
    // A variable already set is replaced, except LD_PRELOAD, which gets the new library first.
    std::string name = add.substr(0, add.find('=') + 1);
    auto old = std::find_if(envStrings.begin(), envStrings.end(), [&](const std::string& e) { return e.rfind(name, 0) == 0; });
    if (old == envStrings.end()) envStrings.push_back(add);
    else if (name == "LD_PRELOAD=") *old = add + ":" + old->substr(name.size());
    else *old = add;
  }
  std::vector<char*> envp;
  for (auto& e : envStrings) envp.push_back(e.data());
  envp.push_back(nullptr);
  pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(outPipe[1], 1);
    ::dup2(errPipe[1], 2);
    for (int fd : {outPipe[0], outPipe[1], errPipe[0], errPipe[1]}) ::close(fd);
    ::close(0);
    if (!faults.cwd.empty() && ::chdir(faults.cwd.c_str()) != 0) ::_exit(126);
    if (faults.fileSizeLimit >= 0) {
      ::signal(SIGXFSZ, SIG_IGN); // writes then fail with EFBIG instead of killing the process
      rlimit limit{rlim_t(faults.fileSizeLimit), rlim_t(faults.fileSizeLimit)};
      ::setrlimit(RLIMIT_FSIZE, &limit);
    }
    ::execve(argv[0], argv.data(), envp.data());
    ::_exit(127);
  }
  ::close(outPipe[1]);
  ::close(errPipe[1]);
  for (int fd : {outPipe[0], errPipe[0]}) ::fcntl(fd, F_SETFL, O_NONBLOCK);
  FaultRun r;
  auto start = std::chrono::steady_clock::now();
  bool watching = bool(faults.watch), exited = false, outOpen = true, errOpen = true;
  int status = 0;
  auto drain = [](int fd, std::string& into) {
    char buf[4096];
    for (;;) {
      ssize_t n = ::read(fd, buf, sizeof buf);
      if (n > 0) into.append(buf, size_t(n));
      else return n == 0 ? false : errno == EAGAIN; // false: closed
    }
  };
  while (!exited || outOpen || errOpen) {
    if (outOpen) outOpen = drain(outPipe[0], r.out);
    if (errOpen) errOpen = drain(errPipe[0], r.err);
    if (!exited && ::waitpid(pid, &status, WNOHANG) == pid) exited = true;
    if (!exited && watching && faults.watch(pid)) watching = false;
    if (!r.timedOut &&
        std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count() > faults.timeoutSeconds) {
      r.timedOut = true;
      ::kill(pid, SIGKILL);
    }
    std::this_thread::sleep_for(std::chrono::microseconds(watching ? 200 : 2000));
  }
  ::close(outPipe[0]);
  ::close(errPipe[0]);
  if (WIFEXITED(status)) r.exitCode = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

} // namespace vkdemo::test
