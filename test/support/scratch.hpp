#pragma once
// Scratch directories of the tests, under $TMPDIR and named by test and pid, so parallel ctest
// runs (each test is its own process) never share one.
#include <unistd.h>

#include <filesystem>
#include <string>
#include <system_error>

namespace pevsched::testing {

// A fresh, empty directory pev_NAME_PID under $TMPDIR (whatever was there is removed). It stays
// after the test, for a look at what a failed test wrote.
inline std::filesystem::path Scratch(const std::string& name) {
  const auto dir = std::filesystem::temp_directory_path() / ("pev_" + name + "_" + std::to_string(::getpid()));
  std::filesystem::remove_all(dir);
  std::filesystem::create_directories(dir);
  return dir;
}

// The same directory, removed with everything in it when the test ends.
class ScratchDir {
 public:
  explicit ScratchDir(const std::string& name) : path_(Scratch(name)) {}
  ~ScratchDir() {
    std::error_code ec;
    std::filesystem::remove_all(path_, ec);
  }
  ScratchDir(const ScratchDir&) = delete;
  ScratchDir& operator=(const ScratchDir&) = delete;
  const std::filesystem::path& path() const { return path_; }
  std::filesystem::path operator/(const std::string& name) const { return path_ / name; }

 private:
  std::filesystem::path path_;
};

}  // namespace pevsched::testing
