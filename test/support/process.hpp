#pragma once
// Child processes a test talks to while they run (started without a shell), and the udpm
// preconditions of the tests that use the real bus. Commands run to completion: support/run.hpp.
#include <arpa/inet.h>
#include <fcntl.h>
#include <poll.h>
#include <signal.h>
#include <sys/resource.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

namespace pevsched::testing {

// One port per test so parallel ctest runs cannot cross-talk (1.3.1 binds INADDR_ANY).
inline std::string UdpmUrl(int port) {
  return "udpm://239.255.76.67:" + std::to_string(port) + "?ttl=0&recv_buf_size=4194304";
}

inline const char* kRouteHint =
    "udpm needs a multicast route; as root run: ip route add 224.0.0.0/4 dev lo";

// True if /proc/net/route has a route (multicast or default) covering LCM's group.
inline bool HasMulticastRoute() {
  in_addr group{};
  inet_pton(AF_INET, "239.255.76.67", &group);
  std::ifstream routes("/proc/net/route");
  std::string line;
  std::getline(routes, line);  // column titles
  while (std::getline(routes, line)) {
    std::istringstream in(line);
    std::string iface, dest, gateway, flags, refcnt, use, metric, mask;
    if (!(in >> iface >> dest >> gateway >> flags >> refcnt >> use >> metric >> mask)) continue;
    // Both columns are the address bytes in memory order, like in_addr::s_addr.
    const auto d = static_cast<uint32_t>(std::stoul(dest, nullptr, 16));
    const auto m = static_cast<uint32_t>(std::stoul(mask, nullptr, 16));
    if ((group.s_addr & m) == d) return true;
  }
  return false;
}

// A unique channel prefix per process: another test run on the same port cannot interfere.
inline std::string Unique(const std::string& name) {
  return name + "_" + std::to_string(::getpid());
}

// In a forked child: replaces it with argv (argv[0] a path), or exits 127.
[[noreturn]] inline void ExecOrExit(const std::vector<std::string>& argv) {
  std::vector<char*> args;
  for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
  args.push_back(nullptr);
  ::execv(args[0], args.data());
  std::perror("execv");
  ::_exit(127);
}

struct Child {
  pid_t pid = -1;
  int out_fd = -1;  // the child's stdout
  int err_fd = -1;  // the child's stderr
};

inline Child Spawn(const std::vector<std::string>& argv) {
  int out[2], err[2];
  if (::pipe(out) != 0 || ::pipe(err) != 0) return {};
  const pid_t pid = ::fork();
  if (pid == 0) {
    ::dup2(out[1], 1);
    ::dup2(err[1], 2);
    ::close(out[0]);
    ::close(err[0]);
    ExecOrExit(argv);
  }
  ::close(out[1]);
  ::close(err[1]);
  return {pid, out[0], err[0]};
}

// Reads fd until a line containing needle arrives (true) or timeout/EOF (false).
inline bool WaitForLine(int fd, const std::string& needle, int timeout_ms, std::string* seen) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  char buf[512];
  while (std::chrono::steady_clock::now() < deadline) {
    pollfd p{fd, POLLIN, 0};
    if (::poll(&p, 1, 100) <= 0) continue;
    const ssize_t n = ::read(fd, buf, sizeof buf);
    if (n <= 0) return false;
    seen->append(buf, static_cast<size_t>(n));
    if (seen->find(needle) != std::string::npos) return true;
  }
  return false;
}

inline std::string ReadAll(int fd) {
  std::string s;
  char buf[512];
  ssize_t n;
  while ((n = ::read(fd, buf, sizeof buf)) > 0) s.append(buf, static_cast<size_t>(n));
  return s;
}

// Exit status of pid, or -1 if it did not exit normally within timeout_ms (it is then killed).
inline int WaitExit(pid_t pid, int timeout_ms) {
  const auto deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(timeout_ms);
  int status = 0;
  while (::waitpid(pid, &status, WNOHANG) == 0) {
    if (std::chrono::steady_clock::now() > deadline) {
      ::kill(pid, SIGKILL);
      ::waitpid(pid, &status, 0);
      return -1;
    }
    ::usleep(10000);
  }
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

// `cmd` started through sh, not waited for; its pid. With own_group it leads a process group of
// its own, so kill(-pid, ...) stops it and everything it started.
inline pid_t StartShell(const std::string& cmd, bool own_group = false) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    if (own_group) ::setsid();
    ::execl("/bin/sh", "sh", "-c", cmd.c_str(), static_cast<char*>(nullptr));
    ::_exit(127);
  }
  return pid;
}

struct ToolRun {
  int code = -1;            // exit code; -1 if killed by a signal (e.g. an abort)
  int signal = 0;
  long max_rss_kb = 0;      // the child's peak resident set (getrusage of the waited child)
};

// Runs argv with stdout and stderr to the files `stdout` and `stderr` of `dir`; waits without a
// deadline (ctest's timeout is the backstop).
inline ToolRun RunArgv(const std::vector<std::string>& argv, const std::filesystem::path& dir) {
  ToolRun r;
  const pid_t pid = ::fork();
  if (pid == 0) {
    const int out = ::open((dir / "stdout").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    const int err = ::open((dir / "stderr").c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
    ::dup2(out, 1);
    ::dup2(err, 2);
    ExecOrExit(argv);
  }
  int status = 0;
  rusage usage{};
  if (pid < 0 || ::wait4(pid, &status, 0, &usage) != pid) return r;
  r.max_rss_kb = usage.ru_maxrss;
  if (WIFEXITED(status)) r.code = WEXITSTATUS(status);
  if (WIFSIGNALED(status)) r.signal = WTERMSIG(status);
  return r;
}

}  // namespace pevsched::testing
