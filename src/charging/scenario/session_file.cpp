#include "charging/scenario/session_file.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "config/limits.hpp"
#include "charging/data/csv_reader.hpp"

namespace pevsched {
namespace {

const std::vector<std::string> kColumns = {"station",     "arrival_slot", "departure_slot", "energy_kwh",
                                           "battery_kwh", "max_power_kw", "ev_model"};

std::vector<Session> FromCsv(const CsvFile& csv, int stations) {
  csv.RequireHeader(kColumns);
  std::vector<Session> sessions;
  std::vector<int> lines;
  for (const auto& row : csv.rows()) {
    Session s;
    const int64_t station = csv.Integer(row, 0);
    if (station < 0 || (stations > 0 && station >= stations))
      csv.Fail(row.line, "station", fmt::format("expected a station in [0, {})", stations));
    s.station = static_cast<int>(station);
    s.arrival_slot = csv.Integer(row, 1);
    s.departure_slot = csv.Integer(row, 2);
    s.energy_kwh = csv.Number(row, 3);
    s.battery_kwh = csv.Number(row, 4);
    s.max_power_kw = csv.Number(row, 5);
    std::string key, expected;
    if (!CheckSession(s, &key, &expected)) csv.Fail(row.line, key, expected);
    s.ev_model = row.fields[6];
    sessions.push_back(s);
    lines.push_back(row.line);
  }
  // One charger per station: its sessions must not overlap.
  std::vector<size_t> order(sessions.size());
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](size_t a, size_t b) {
    return sessions[a].station != sessions[b].station ? sessions[a].station < sessions[b].station
                                                      : sessions[a].arrival_slot < sessions[b].arrival_slot;
  });
  for (size_t k = 1; k < order.size(); ++k) {
    const Session& prev = sessions[order[k - 1]];
    const Session& cur = sessions[order[k]];
    if (prev.station == cur.station && cur.arrival_slot < prev.departure_slot)
      csv.Fail(lines[order[k]], "arrival_slot",
               fmt::format("expected no overlap with station {}'s session on line {} (plugged until slot {})",
                           cur.station, lines[order[k - 1]], prev.departure_slot));
  }
  return sessions;
}

}  // namespace

bool CheckSession(const Session& s, std::string* key, std::string* expected) {
  auto fail = [&](const char* k, std::string why) {
    *key = k;
    *expected = std::move(why);
    return false;
  };
  if (s.arrival_slot < 0 || s.arrival_slot >= limits::kMaxAbsoluteSlot)
    return fail("arrival_slot", fmt::format("expected a slot in [0, {}), got {}", limits::kMaxAbsoluteSlot, s.arrival_slot));
  if (s.departure_slot <= s.arrival_slot || s.departure_slot > limits::kMaxAbsoluteSlot)
    return fail("departure_slot", fmt::format("expected a departure after the arrival slot {} and <= {}, got {}",
                                              s.arrival_slot, limits::kMaxAbsoluteSlot, s.departure_slot));
  if (!(s.battery_kwh > 0.0 && s.battery_kwh <= limits::kMaxBatteryKwh))
    return fail("battery_kwh", fmt::format("expected a capacity in (0, {}] kWh, got {}", limits::kMaxBatteryKwh, s.battery_kwh));
  if (!(s.energy_kwh >= 0.0 && s.energy_kwh <= s.battery_kwh))
    return fail("energy_kwh", fmt::format("expected an energy in [0, battery_kwh = {}] kWh, got {}", s.battery_kwh, s.energy_kwh));
  if (!(s.max_power_kw > 0.0 && s.max_power_kw <= limits::kMaxChargerKw))
    return fail("max_power_kw", fmt::format("expected a power in (0, {}] kW, got {}", limits::kMaxChargerKw, s.max_power_kw));
  return true;
}

std::string SessionsCsv(const std::vector<Session>& sessions, const std::vector<std::string>& comments) {
  std::string out;
  for (const auto& c : comments) out += "# " + c + "\n";
  for (size_t k = 0; k < kColumns.size(); ++k) out += (k ? "," : "") + kColumns[k];
  out += "\n";
  for (const Session& s : sessions)
    out += fmt::format("{},{},{},{},{},{},{}\n", s.station, s.arrival_slot, s.departure_slot, s.energy_kwh,
                       s.battery_kwh, s.max_power_kw, s.ev_model);
  return out;
}

std::vector<Session> ReadSessionsFile(const std::string& path, int stations) {
  return FromCsv(CsvFile::Read(path, /*allow_comments=*/true), stations);
}

std::vector<Session> ParseSessionsCsv(const std::string& text, const std::string& name, int stations) {
  return FromCsv(CsvFile::Parse(text, name, /*allow_comments=*/true), stations);
}

}  // namespace pevsched
