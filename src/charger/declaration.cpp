#include "charger/declaration.hpp"

#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/json_file.hpp"
#include "io/output_dir.hpp"

namespace pevsched::charger {

std::string DeclarationPath(const std::string& dir, int station) {
  return (std::filesystem::path(dir) / fmt::format("declared_{}.json", station)).string();
}

Declaration ReadDeclaration(const std::string& path) {
  const JsonFile f = JsonFile::Read(path);
  f.Object({}, {"connector", "departure_utc", "energy_wh", "max_power_w", "declared_utc"});
  Declaration d;
  d.connector = static_cast<int>(f.Integer({"connector"}, 1, 1000));
  d.departure_utc = f.Integer({"departure_utc"}, 0, 253402300799);
  d.energy_wh = f.Number({"energy_wh"}, 0, 200000, "Wh");
  if (f.At({}).contains("max_power_w")) d.max_power_w = f.Number({"max_power_w"}, 0, 1e7, "W (0: not declared)");
  d.declared_utc = f.Integer({"declared_utc"}, 0, 253402300799);
  return d;
}

void WriteDeclaration(const std::string& path, const Declaration& d) {
  const nlohmann::json j = {{"connector", d.connector}, {"departure_utc", d.departure_utc},
                            {"energy_wh", d.energy_wh}, {"max_power_w", d.max_power_w}, {"declared_utc", d.declared_utc}};
  WriteFileAtomic(path, j.dump() + "\n");
}

bool ApplyDeclaration(const Declaration& d, ChargerState* state) {
  Transaction* t = state->OpenOn(d.connector);
  if (!t) return false;
  if (t->needs_source != "charger") {
    t->departure_utc = d.departure_utc;
    t->need_wh = d.energy_wh;
    t->needs_source = "declared";
  }
  if (d.max_power_w > 0) t->ev_max_w = d.max_power_w;
  return true;
}

}  // namespace pevsched::charger
