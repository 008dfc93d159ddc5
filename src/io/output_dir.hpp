#pragma once
// Results are written into a fresh sibling directory and renamed into place at the end, so a
// failure never leaves a half-written --out DIR behind.
#include <filesystem>
#include <string>

namespace pevsched {

class StagedOutputDir {
 public:
  explicit StagedOutputDir(std::filesystem::path final_dir);
  ~StagedOutputDir();  // removes the staging directory unless committed

  const std::filesystem::path& path() const { return staging_; }
  // Writes `text` to path()/name through a temp file, fsync and rename.
  void WriteFile(const std::string& name, const std::string& text) const;
  // Replaces the final directory with the staged one.
  void Commit();

 private:
  std::filesystem::path final_;
  std::filesystem::path staging_;
  bool committed_ = false;
};

// Writes a file atomically: temp file in the same directory, fsync, rename.
void WriteFileAtomic(const std::filesystem::path& path, const std::string& text);

}  // namespace pevsched
