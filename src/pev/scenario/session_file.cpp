#include "pev/scenario/session_file.hpp"

#include <algorithm>
#include <numeric>

#include <fmt/format.h>

#include "pev/data/csv_reader.hpp"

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
    if (s.departure_slot <= s.arrival_slot)
      csv.Fail(row.line, "departure_slot", "expected a departure after the arrival slot");
    s.energy_kwh = csv.Number(row, 3);
    if (s.energy_kwh < 0.0) csv.Fail(row.line, "energy_kwh", "expected an energy >= 0");
    s.battery_kwh = csv.Number(row, 4);
    if (!(s.battery_kwh > 0.0)) csv.Fail(row.line, "battery_kwh", "expected a capacity > 0");
    s.max_power_kw = csv.Number(row, 5);
    if (!(s.max_power_kw > 0.0)) csv.Fail(row.line, "max_power_kw", "expected a power > 0");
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
