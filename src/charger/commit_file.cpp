#include "charger/commit_file.hpp"

#include <filesystem>

#include <fmt/format.h>

#include "config/json_file.hpp"
#include "config/limits.hpp"
#include "io/output_dir.hpp"

namespace pevsched::charger {

std::string CommitPath(const std::string& dir, int station) {
  return (std::filesystem::path(dir) / fmt::format("commit_{}.json", station)).string();
}

Commit ReadCommit(const std::string& path) {
  const JsonFile f = JsonFile::Read(path);
  f.Object({}, {"start_utc", "slot_seconds", "x_kw"});
  Commit c;
  c.start_utc = f.Integer({"start_utc"}, 0, 253402300799);
  c.slot_seconds = static_cast<int>(f.Integer({"slot_seconds"}, 60, 3600));
  const auto& x = f.At({"x_kw"});
  if (!x.is_array() || x.empty() || x.size() > static_cast<size_t>(limits::kMaxHorizonSlots))
    f.Fail({"x_kw"}, fmt::format("an array of 1 to {} powers in kW", limits::kMaxHorizonSlots));
  for (size_t s = 0; s < x.size(); ++s) c.x_kw.push_back(f.Number({"x_kw", std::to_string(s)}, 0, 1000, "kW"));
  return c;
}

void WriteCommit(const std::string& path, const Commit& c) {
  const nlohmann::json j = {{"start_utc", c.start_utc}, {"slot_seconds", c.slot_seconds}, {"x_kw", c.x_kw}};
  WriteFileAtomic(path, j.dump() + "\n");
}

}  // namespace pevsched::charger
