#include "io/output_dir.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <cerrno>
#include <cstring>
#include <stdexcept>

#include <fmt/format.h>

namespace pevsched {

void WriteFileAtomic(const std::filesystem::path& path, const std::string& text) {
  const std::string tmp = path.string() + fmt::format(".tmp-{}", ::getpid());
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
  if (::fsync(fd) != 0 || ::close(fd) != 0)
    throw std::runtime_error(fmt::format("cannot flush {}: {}", tmp, std::strerror(errno)));
  std::filesystem::rename(tmp, path);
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
