#include "charging/data/pev_data.hpp"

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <utility>
#include <vector>

#include <fmt/format.h>

#include "config/config_error.hpp"
#include "config/read_file.hpp"
#include "charging/data/csv_reader.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {
namespace {

// "2023-01-01T05:00:00Z" -> hours since the epoch; false if not a whole UTC hour.
bool ParseUtcHour(const std::string& s, int64_t* key) {
  int y = 0, m = 0, d = 0, hh = 0, mm = 0, ss = 0, used = 0;
  if (std::sscanf(s.c_str(), "%4d-%2d-%2dT%2d:%2d:%2dZ%n", &y, &m, &d, &hh, &mm, &ss, &used) != 6 ||
      used != static_cast<int>(s.size()) || hh < 0 || hh > 23 || mm != 0 || ss != 0)
    return false;
  const std::chrono::year_month_day ymd{std::chrono::year{y}, std::chrono::month{static_cast<unsigned>(m)},
                                        std::chrono::day{static_cast<unsigned>(d)}};
  if (!ymd.ok()) return false;
  *key = static_cast<int64_t>(std::chrono::sys_days{ymd}.time_since_epoch().count()) * 24 + hh;
  return true;
}

void RequirePositiveSum(const CsvFile& csv, const std::vector<double>& v, const std::string& column) {
  double sum = 0.0;
  for (double x : v) sum += x;
  if (!(sum > 0.0)) csv.Fail(csv.header_line(), column, "expected weights that do not all vanish");
}

}  // namespace

std::string DataFiles::Path(const std::string& file) const {
  return (std::filesystem::path(dir) / file).string();
}

DayAheadPrices LoadDayAheadPrices(const std::string& path) {
  const CsvFile csv = CsvFile::Read(path);
  csv.RequireHeader({"datetime_utc", "price_eur_per_mwh"});
  DayAheadPrices p;
  for (const auto& row : csv.rows()) {
    int64_t key = 0;
    if (!ParseUtcHour(row.fields[0], &key))
      csv.Fail(row.line, "datetime_utc", "expected a whole UTC hour 'YYYY-MM-DDTHH:00:00Z', got '" + row.fields[0] + "'");
    if (!p.index.Append(key)) csv.Fail(row.line, "datetime_utc", "expected hours in ascending order");
    p.eur_per_mwh.push_back(csv.Number(row, 1));
  }
  if (p.index.empty()) csv.Fail(csv.header_line(), "", "expected at least one price row");
  return p;
}

HouseLoads LoadHouseLoads(const std::string& path, int year) {
  const CsvFile csv = CsvFile::Read(path);
  const auto& h = csv.header();
  if (h.size() < 2 || h[0] != "slot")
    csv.Fail(csv.header_line(), "", "expected the header 'slot,<house>_kw,...' with at least one house");
  HouseLoads loads;
  loads.year = year;
  loads.houses.assign(h.begin() + 1, h.end());
  const std::chrono::year y{year};
  const int64_t slots_in_year = (y.is_leap() ? 366 : 365) * static_cast<int64_t>(kSlotsPerDay);
  for (const auto& row : csv.rows()) {
    const int64_t slot = csv.Integer(row, 0);
    if (slot < 0 || slot >= slots_in_year)
      csv.Fail(row.line, "slot", fmt::format("expected a 15-min slot of {} in [0, {})", year, slots_in_year));
    if (!loads.index.Append(slot)) csv.Fail(row.line, "slot", "expected slots in ascending order");
    for (size_t c = 1; c < h.size(); ++c) loads.kw.push_back(csv.Number(row, c));
  }
  if (loads.index.empty()) csv.Fail(csv.header_line(), "", "expected at least one load row");
  return loads;
}

KindCurves LoadArrivalCurves(const std::string& path) {
  const CsvFile csv = CsvFile::Read(path);
  const auto& h = csv.header();
  if (h.size() < 2 || h[0] != "Arrival time")
    csv.Fail(csv.header_line(), "", "expected the header 'Arrival time,<kind>,...'");
  KindCurves curves;
  curves.kinds.assign(h.begin() + 1, h.end());
  curves.values.assign(curves.kinds.size(), {});
  if (csv.rows().size() != static_cast<size_t>(kSlotsPerDay))
    csv.Fail(csv.header_line(), "", fmt::format("expected {} rows, one per 15 min, got {}", kSlotsPerDay, csv.rows().size()));
  for (size_t r = 0; r < csv.rows().size(); ++r) {
    const auto& row = csv.rows()[r];
    const std::string want = fmt::format("{:02d}:{:02d}", r * kSlotMinutes / 60, r * kSlotMinutes % 60);
    if (row.fields[0] != want) csv.Fail(row.line, h[0], "expected '" + want + "', got '" + row.fields[0] + "'");
    for (size_t c = 1; c < h.size(); ++c) {
      const double v = csv.Number(row, c);
      if (v < 0.0) csv.Fail(row.line, h[c], "expected a percentage >= 0");
      curves.values[c - 1].push_back(v);
    }
  }
  for (size_t k = 0; k < curves.kinds.size(); ++k) RequirePositiveSum(csv, curves.values[k], curves.kinds[k]);
  return curves;
}

KindCurves LoadExceedanceCurves(const std::string& path) {
  const CsvFile csv = CsvFile::Read(path);
  const auto& h = csv.header();
  if (h.size() < 2 || h[0] != "Percentage of charging events")
    csv.Fail(csv.header_line(), "", "expected the header 'Percentage of charging events,<kind>,...'");
  if (csv.rows().size() != 101) csv.Fail(csv.header_line(), "", "expected 101 rows, percentages 0..100");
  KindCurves curves;
  curves.kinds.assign(h.begin() + 1, h.end());
  curves.values.assign(curves.kinds.size(), {});
  for (size_t r = 0; r < csv.rows().size(); ++r) {
    const auto& row = csv.rows()[r];
    if (csv.Integer(row, 0) != static_cast<int64_t>(r))
      csv.Fail(row.line, h[0], fmt::format("expected the percentage {}", r));
    for (size_t c = 1; c < h.size(); ++c) {
      const double v = csv.Number(row, c);
      if (v < 0.0) csv.Fail(row.line, h[c], "expected a value >= 0");
      // Row p is what p % of sessions reach, so it cannot grow with p.
      if (r > 0 && v > curves.values[c - 1].back())
        csv.Fail(row.line, h[c], "expected values that do not increase with the percentage");
      curves.values[c - 1].push_back(v);
    }
  }
  return curves;
}

std::vector<std::vector<double>> LoadStayGivenArrivalHour(const std::string& path) {
  const CsvFile csv = CsvFile::Read(path);
  const auto& h = csv.header();
  if (h.size() < 2 || h[0] != "arrival_hour")
    csv.Fail(csv.header_line(), "", "expected the header 'arrival_hour,stay_0min,stay_10min,...'");
  for (size_t c = 1; c < h.size(); ++c)
    if (h[c] != fmt::format("stay_{}min", 10 * (c - 1)))
      csv.Fail(csv.header_line(), h[c], fmt::format("expected the column 'stay_{}min'", 10 * (c - 1)));
  if (csv.rows().size() != 24) csv.Fail(csv.header_line(), "", "expected 24 rows, arrival hours 0..23");
  std::vector<std::vector<double>> weight;
  for (size_t r = 0; r < 24; ++r) {
    const auto& row = csv.rows()[r];
    if (csv.Integer(row, 0) != static_cast<int64_t>(r)) csv.Fail(row.line, h[0], fmt::format("expected the hour {}", r));
    std::vector<double> w;
    for (size_t c = 1; c < h.size(); ++c) {
      w.push_back(csv.Number(row, c));
      if (w.back() < 0.0) csv.Fail(row.line, h[c], "expected a probability >= 0");
    }
    double sum = 0.0;
    for (double x : w) sum += x;
    if (!(sum > 0.0)) csv.Fail(row.line, "", "expected a row whose weights do not all vanish");
    weight.push_back(std::move(w));
  }
  return weight;
}

FleetData LoadFleetData(const DataFiles& f) {
  // Each file is first checked by its key, so a missing one is named by the key that names it
  // and by data.dir it was looked up in, not by its path alone.
  std::vector<std::pair<std::string, std::string>> files = {
      {"data.day_ahead", f.day_ahead},         {"data.house_loads", f.house_loads},
      {"data.ev_specs", f.ev_specs},           {"data.arrival_weekday", f.arrival_weekday},
      {"data.arrival_weekend", f.arrival_weekend}, {"data.energy_demand", f.energy_demand},
      {"data.connection_time", f.connection_time}, {"data.time_of_stay", f.time_of_stay}};
  for (const auto& [name, file] : f.tariffs) files.push_back({"data.tariffs." + name, file});
  for (const auto& [key, file] : files)
    RequireReadable(f.Path(file), key, std::filesystem::path(file).is_absolute() ? "" : "'" + file + "' in data.dir " + f.dir);
  FleetData d;
  d.day_ahead = LoadDayAheadPrices(f.Path(f.day_ahead));
  d.house_loads = LoadHouseLoads(f.Path(f.house_loads), f.house_loads_year);
  d.ev_models = LoadEvModels(f.Path(f.ev_specs));
  d.elaad.arrival_weekday = LoadArrivalCurves(f.Path(f.arrival_weekday));
  d.elaad.arrival_weekend = LoadArrivalCurves(f.Path(f.arrival_weekend));
  d.elaad.energy_kwh = LoadExceedanceCurves(f.Path(f.energy_demand));
  d.elaad.connection_h = LoadExceedanceCurves(f.Path(f.connection_time));
  d.elaad.stay_weight = LoadStayGivenArrivalHour(f.Path(f.time_of_stay));
  for (const auto& [name, file] : f.tariffs) d.tou[name] = LoadTouTariff(f.Path(file), name);
  return d;
}

}  // namespace pevsched
