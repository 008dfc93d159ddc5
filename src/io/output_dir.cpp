#include "io/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace pevsched {

namespace {

// Removes the temporaries and throws: a failed write leaves the old files and nothing beside them.
[[noreturn]] void Abandon(const std::vector<std::string>& temps, const std::string& what) {
  for (const std::string& tmp : temps) ::unlink(tmp.c_str());
  throw std::runtime_error(what);
}

// Opens the temp file `tmp` and writes `text` to it, unflushed; returns its descriptor. On a
// failure the temp file is removed.
int WriteTemp(const std::string& tmp, const std::string& text) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      Abandon({tmp}, fmt::format("cannot write {}: {}", tmp, std::strerror(error)));
    }
    done += static_cast<size_t>(n);
  }
  return fd;
}

std::string TempPath(const std::filesystem::path& path) { return path.string() + fmt::format(".tmp-{}", ::getpid()); }

}  // namespace

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  WriteFilesAtomic({{path, text}});
}

void WriteFilesAtomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files) {
  std::vector<std::string> temps;
  std::vector<int> fds;
  try {
    for (const auto& [path, text] : files) {
      temps.push_back(TempPath(path));
      fds.push_back(WriteTemp(temps.back(), text));
    }
  } catch (const std::exception& e) {
    for (int fd : fds) ::close(fd);
    Abandon(temps, e.what());
  }
  bool flushed = true;
  size_t failed = 0;
  int error = 0;
  for (size_t f = 0; f < fds.size(); ++f)  // the first fsync commits the journal for all of them
    if ((::fsync(fds[f]) != 0 || ::close(fds[f]) != 0) && flushed) flushed = false, failed = f, error = errno;
  if (!flushed) Abandon(temps, fmt::format("cannot flush {}: {}", temps[failed], std::strerror(error)));
  for (size_t f = 0; f < files.size(); ++f)
    if (::rename(temps[f].c_str(), files[f].first.c_str()) != 0) {
      const int why = errno;
      Abandon(std::vector<std::string>(temps.begin() + static_cast<std::ptrdiff_t>(f), temps.end()),
              fmt::format("cannot write {}: {}", files[f].first.string(), std::strerror(why)));
    }
}


StagedOutputDir::StagedOutputDir(std::filesystem::path final_dir) : final_(std::move(final_dir)) {
  // An existing file is a mistyped --out, not an output directory to replace.
  if (std::filesystem::exists(final_) && !std::filesystem::is_directory(final_))
    throw std::runtime_error(fmt::format("{} is a file, not a directory: give a directory to write into", final_.string()));
  if (final_.has_parent_path()) std::filesystem::create_directories(final_.parent_path());
  staging_ = final_;
  staging_ += fmt::format(".staging-{}", ::getpid());
  std::filesystem::remove_all(staging_);
  std::filesystem::create_directories(staging_);
}

StagedOutputDir::~StagedOutputDir() {
  if (committed_) return;
  std::error_code ignored;
  std::filesystem::remove_all(staging_, ignored);
}

void StagedOutputDir::WriteFile(const std::string& name, const std::string& text) const {
  WriteFileAtomic(staging_ / name, text);
}

void StagedOutputDir::Commit() {
  std::filesystem::path old = final_;
  old += fmt::format(".old-{}", ::getpid());
  const bool had = std::filesystem::exists(final_);
  if (had) std::filesystem::rename(final_, old);
  std::filesystem::rename(staging_, final_);
  committed_ = true;
  if (had) std::filesystem::remove_all(old);
}

}  // namespace pevsched
