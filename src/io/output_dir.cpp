#include "io/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace pevsched {

namespace {

// Opens the temp file for `path` and writes `text` to it, unflushed; returns its descriptor.
int WriteTemp(const std::string& tmp, const std::string& text) {
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      ::close(fd);
      throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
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

void WriteFilesAtomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files, bool flush) {
  std::vector<int> fds;
  try {
    for (const auto& [path, text] : files) fds.push_back(WriteTemp(TempPath(path), text));
  } catch (...) {
    for (int fd : fds) ::close(fd);
    throw;
  }
  bool flushed = true;
  size_t failed = 0;
  for (size_t f = 0; f < fds.size(); ++f)  // the first fsync commits the journal for all of them
    if (((flush && ::fsync(fds[f]) != 0) || ::close(fds[f]) != 0) && flushed) flushed = false, failed = f;
  if (!flushed)
    throw std::runtime_error(fmt::format("cannot flush {}: {}", TempPath(files[failed].first), std::strerror(errno)));
  for (const auto& [path, text] : files) std::filesystem::rename(TempPath(path), path);
}

void SyncFilesystem(const std::filesystem::path& dir) {
  const int fd = ::open(dir.c_str(), O_RDONLY | O_DIRECTORY);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot open {}: {}", dir.string(), std::strerror(errno)));
  const int rc = ::syncfs(fd);
  const int err = errno;
  ::close(fd);
  if (rc != 0) throw std::runtime_error(fmt::format("cannot flush {}: {}", dir.string(), std::strerror(err)));
}

StagedOutputDir::StagedOutputDir(std::filesystem::path final_dir) : final_(std::move(final_dir)) {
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
