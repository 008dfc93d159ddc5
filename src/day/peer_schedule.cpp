#include "day/peer_schedule.hpp"

#include <cctype>
#include <set>

#include <fmt/format.h>

#include "config/config_error.hpp"
#include "day/day_kpis.hpp"
#include "day/day_report.hpp"
#include "charging/data/csv_reader.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {
namespace {

bool IsPeerName(const std::string& name) {
  if (name.empty()) return false;
  for (char c : name)
    if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
  return true;
}

std::vector<std::string> PeerHeader(int stations) {
  std::vector<std::string> names{"slot"};
  for (int i = 0; i < stations; ++i) names.push_back(fmt::format("station_{}_kw", i));
  return names;
}

}  // namespace

std::vector<std::vector<double>> ReadPeerCsv(const std::string& path, int stations, int64_t k0, int64_t k1) {
  const CsvFile csv = CsvFile::Read(path);
  csv.RequireHeader(PeerHeader(stations));
  std::vector<std::vector<double>> kw(static_cast<size_t>(k1 - k0 + 1));
  for (const CsvFile::Row& row : csv.rows()) {
    const int64_t k = csv.Integer(row, 0);
    if (k < k0 || k > k1) csv.Fail(row.line, "slot", fmt::format("a slot of the day, {}..{}, got {}", k0, k1, k));
    std::vector<double>& slot = kw[static_cast<size_t>(k - k0)];
    if (!slot.empty()) csv.Fail(row.line, "slot", fmt::format("each slot once, got slot {} again", k));
    for (int i = 0; i < stations; ++i) {
      const double p = csv.Number(row, static_cast<size_t>(i) + 1);
      if (p < 0) csv.Fail(row.line, csv.header()[static_cast<size_t>(i) + 1], fmt::format("a power >= 0 kW, got {}", p));
      slot.push_back(p);
    }
  }
  for (size_t t = 0; t < kw.size(); ++t)
    if (kw[t].empty())
      csv.Fail(0, "slot", fmt::format("one row per slot {}..{}, slot {} is missing", k0, k1, k0 + static_cast<int64_t>(t)));
  return kw;
}

PeerSchedule LoadPeerSchedule(const std::string& name_eq_file, const FleetInputs& in, int64_t k0, int64_t k1) {
  const size_t eq = name_eq_file.find('=');
  PeerSchedule peer;
  peer.name = name_eq_file.substr(0, eq);
  if (eq == std::string::npos || !IsPeerName(peer.name) || eq + 1 == name_eq_file.size())
    throw ConfigError("command line", 0, "--peer", "NAME=FILE with NAME of letters, digits and _, got '" + name_eq_file + "'");
  const std::vector<std::vector<double>> kw = ReadPeerCsv(name_eq_file.substr(eq + 1), in.config.stations, k0, k1);
  peer.schedule = ApplyDay(in, k0, k1, [&](int64_t k, const std::vector<double>&) { return kw[static_cast<size_t>(k - k0)]; });
  return peer;
}

void RequireDistinctPeerNames(const std::vector<PeerSchedule>& peers) {
  std::set<std::string> seen;
  for (const PeerSchedule& p : peers)
    if (!seen.insert(p.name).second)
      throw ConfigError("command line", 0, "--peer", "a distinct NAME per peer, got '" + p.name + "' twice");
}

nlohmann::json PeersKpisJson(const FleetInputs& in, const DayProblem& day, const std::vector<PeerSchedule>& peers,
                             double offline_cost, double max_deliverable_kwh) {
  nlohmann::json j = nlohmann::json::object();
  for (const PeerSchedule& p : peers)
    j[p.name] = KpisJson(in.config, ComputeDayKpis(in, day, p.schedule), offline_cost, max_deliverable_kwh);
  return j;
}

nlohmann::json PeerInputsJson(const FleetInputs& in, const DayProblem& day) {
  const FleetConfig& c = in.config;
  nlohmann::json j;
  j["from_slot"] = day.first_slot;
  j["to_slot"] = day.first_slot + day.problem.slots - 1;
  j["slot_minutes"] = kSlotMinutes;
  j["stations"] = nlohmann::json::array();
  for (const StationSpec& spec : c.station_specs) j["stations"].push_back({{"p_max_kw", spec.p_max_kw}, {"eta", spec.eta}});
  j["available_kw"] = std::vector<double>(day.problem.b.data(), day.problem.b.data() + day.problem.b.size());
  j["sessions"] = nlohmann::json::array();
  for (int s : day.session_of_agent) {
    const Session& e = in.sessions[s];
    j["sessions"].push_back({{"index", s}, {"station", e.station}, {"arrival_slot", e.arrival_slot},
                             {"departure_slot", e.departure_slot}, {"energy_kwh", e.energy_kwh},
                             {"max_power_kw", e.max_power_kw}});
  }
  return j;
}

}  // namespace pevsched
