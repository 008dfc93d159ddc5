#include "io/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace pevsched {

namespace {

// Removes the temporary and throws: a failed write leaves the old file and nothing beside it.
[[noreturn]] void Abandon(const std::string& tmp, const std::string& what) {
  ::unlink(tmp.c_str());
  throw std::runtime_error(what);
}

}  // namespace

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  const std::string tmp = path.string() + fmt::format(".tmp-{}", ::getpid());
  const int fd = ::open(tmp.c_str(), O_WRONLY | O_CREAT | O_TRUNC, 0644);
  if (fd < 0) throw std::runtime_error(fmt::format("cannot write {}: {}", tmp, std::strerror(errno)));
  size_t done = 0;
  while (done < text.size()) {
    const ssize_t n = ::write(fd, text.data() + done, text.size() - done);
    if (n < 0) {
      if (errno == EINTR) continue;
      const int error = errno;
      ::close(fd);
      Abandon(tmp, fmt::format("cannot write {}: {}", tmp, std::strerror(error)));
    }
    done += static_cast<size_t>(n);
  }
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    Abandon(tmp, fmt::format("cannot flush {}: {}", tmp, std::strerror(errno)));
  if (::rename(tmp.c_str(), path.c_str()) != 0)
    Abandon(tmp, fmt::format("cannot write {}: {}", path.string(), std::strerror(errno)));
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
