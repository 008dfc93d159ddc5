#pragma once
// Results are written into a fresh sibling directory and renamed into place at the end, so a
// failure never leaves a half-written --out DIR behind.
#include <filesystem>
#include <string>
#include <utility>
#include <vector>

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
// The same for several files at once: every temp file written, then all flushed (the first
// fsync commits the journal for the rest, so N files cost about one flush), then each renamed.
// Each file is replaced atomically; a crash between two renames leaves some files new and the
// others old, as N calls of WriteFileAtomic would.
void WriteFilesAtomic(const std::vector<std::pair<std::filesystem::path, std::string>>& files);

}  // namespace pevsched
