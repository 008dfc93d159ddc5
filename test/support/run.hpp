#pragma once
// Running a command as a user runs it (through sh) and keeping its exit code and what it printed.
// Child processes that a test talks to while they run are support/process.hpp.
#include <sys/wait.h>

#include <cstdio>
#include <cstdlib>
#include <filesystem>
#include <functional>
#include <string>

#include "support/files.hpp"
#include "support/paths.hpp"

namespace pevsched::testing {

struct ShellRun {
  int code = -1;  // the exit code; -1 when killed by a signal
  std::string output;
};

// The exit code of a pclose()d command; -1 when it did not exit by itself.
inline int ExitCode(int status) { return WIFEXITED(status) ? WEXITSTATUS(status) : -1; }

// `cmd` through popen, each line of its stdout given to `on_line` as it arrives (with its '\n';
// any bytes, NULs too).
inline int ShellLines(const std::string& cmd, const std::function<void(const std::string&)>& on_line) {
  FILE* pipe = popen(cmd.c_str(), "r");
  if (pipe == nullptr) return -1;
  char* line = nullptr;
  size_t capacity = 0;
  for (ssize_t n; (n = ::getline(&line, &capacity, pipe)) > 0;) on_line(std::string(line, static_cast<size_t>(n)));
  std::free(line);
  return ExitCode(pclose(pipe));
}

// `cmd` with its stdout and stderr together in output.
inline ShellRun Shell(const std::string& cmd) {
  ShellRun r;
  r.code = ShellLines(cmd + " 2>&1", [&](const std::string& line) { r.output += line; });
  return r;
}

// A binary of BinDir() with `args`, stdout and stderr together.
inline ShellRun RunTool(const std::string& tool, const std::string& args) { return Shell(Tool(tool) + " " + args); }

struct SplitRun {
  int code = -1;
  std::string out, err;  // stdout and stderr apart
};

// `cmd` with stdout and stderr kept apart (stderr through a file of `dir`).
inline SplitRun ShellSplit(const std::string& cmd, const std::filesystem::path& dir) {
  const std::filesystem::path err = dir / "stderr.txt";
  SplitRun r;
  r.code = ShellLines(cmd + " 2>'" + err.string() + "'", [&](const std::string& line) { r.out += line; });
  r.err = ReadText(err);
  std::filesystem::remove(err);
  return r;
}

}  // namespace pevsched::testing
