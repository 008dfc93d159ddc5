#include "fleet/ocpp_sessions.hpp"

#include <algorithm>
#include <iterator>
#include <map>
#include <cmath>
#include <tuple>

#include "charger/charger_state.hpp"
#include "charger/commit_file.hpp"

namespace pevsched {
namespace {

int64_t FloorDiv(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }
int64_t CeilDiv(int64_t a, int64_t b) { return -FloorDiv(-a, b); }

struct Candidate {
  Session session;
  int64_t started_utc = 0;
  std::string id;
  double delivered_kwh = 0.0;
  double tolerance_kwh = 0.0;
};

Candidate FromTransaction(const FleetConfig& config, int station, const charger::Transaction& t) {
  const int64_t zero = OcppSlotUtc(config, 0), slot_s = config.chargers.slot_seconds;
  const StationSpec& spec = config.station_specs[station];
  Candidate c;
  c.started_utc = t.started_utc;
  c.id = t.id;
  Session& s = c.session;
  s.station = station;
  s.arrival_slot = CeilDiv(t.started_utc - zero, slot_s);
  s.departure_slot = FloorDiv(t.departure_utc - zero, slot_s);
  if (!t.Open()) s.departure_slot = std::min(s.departure_slot, CeilDiv(t.ended_utc - zero, slot_s));
  s.departure_slot = std::max(s.departure_slot, s.arrival_slot);  // gone within its first slot
  s.energy_kwh = t.need_wh / 1000.0;
  s.battery_kwh = s.energy_kwh;  // OCPP says no capacity
  // The EV's AC limit when declared or sent (evMaxCurrent), else the charger's rating stands for it.
  s.max_power_kw = t.ev_max_w > 0 ? std::min(spec.p_max_kw, t.ev_max_w / 1000.0) : spec.p_max_kw;
  s.ev_model = "ocpp:" + t.id;
  const double scenario_per_ocpp = 900.0 / static_cast<double>(slot_s);
  c.delivered_kwh = spec.eta * t.EnergyWh() / 1000.0 * scenario_per_ocpp;
  // register - meterStart, each read to the resolution (and 1e-6 Wh of floating point).
  c.tolerance_kwh = spec.eta * (config.chargers.meter_resolution_wh + 1e-6) / 1000.0 * scenario_per_ocpp;
  return c;
}

}  // namespace

int64_t OcppSlotUtc(const FleetConfig& config, int64_t k) {
  return UtcEpochSeconds(config.clock.start()) + k * config.chargers.slot_seconds;
}

OcppFleetSessions OcppSessions(const FleetConfig& config, const std::string& state_dir, int64_t k,
                               int64_t now_utc) {
  const int64_t boundary = OcppSlotUtc(config, k);
  std::vector<Candidate> all;
  OcppFleetSessions out;
  out.reserved_kw.assign(config.stations, 0.0);
  for (int i = 0; i < config.stations; ++i) {
    const charger::ChargerState state = charger::LoadChargerState(state_dir, i, "");
    bool uncontrolled = false, open = false;
    for (const auto& [id, t] : state.transactions) {
      if (t.started_utc > boundary) continue;  // a later horizon's
      all.push_back(FromTransaction(config, i, t));
      uncontrolled = uncontrolled || (t.uncontrolled && t.Open());
      open = open || t.Open();
    }
    const bool online = charger::ChargerOnline(state_dir, i, now_utc, config.chargers.stale_after_s);
    const bool unverified = open && !state.verified && config.chargers.reserve_unverified;
    if (uncontrolled || !online || unverified) out.reserved_kw[i] = config.station_specs[i].p_max_kw;
  }
  std::stable_sort(all.begin(), all.end(), [](const Candidate& a, const Candidate& b) {
    return std::tie(a.session.arrival_slot, a.session.station, a.started_utc, a.id) <
           std::tie(b.session.arrival_slot, b.session.station, b.started_utc, b.id);
  });
  for (const Candidate& c : all) {
    out.sessions.push_back(c.session);
    out.delivered_kwh.push_back(c.delivered_kwh);
    out.meter_tolerance_kwh.push_back(c.tolerance_kwh);
  }
  return out;
}

double DeliveredKwh(double metered_kwh, double recorded_kwh, double tolerance_kwh) {
  return std::abs(metered_kwh - recorded_kwh) <= tolerance_kwh ? recorded_kwh : metered_kwh;
}

namespace {

// The register at `utc`, linear between the readings around it, clamped to the first and last.
double RegisterAt(const std::map<int64_t, double>& readings, int64_t utc) {
  const auto after = readings.lower_bound(utc);
  if (after == readings.end()) return std::prev(after)->second;
  if (after->first == utc || after == readings.begin()) return after->second;
  const auto before = std::prev(after);
  const double share = static_cast<double>(utc - before->first) / static_cast<double>(after->first - before->first);
  return before->second + share * (after->second - before->second);
}

}  // namespace

std::vector<double> OcppMeteredFleetKw(const FleetConfig& config, const std::string& state_dir, int64_t k0, int64_t k1) {
  std::vector<double> kw(static_cast<size_t>(std::max<int64_t>(k1 - k0 + 1, 0)), 0.0);
  const double hours_per_slot = config.chargers.slot_seconds / 3600.0;
  for (int i = 0; i < config.stations; ++i)
    for (const auto& [id, t] : charger::LoadChargerState(state_dir, i, "").transactions) {
      if (t.readings.empty()) continue;
      for (int64_t k = k0; k <= k1; ++k) {
        const double wh = RegisterAt(t.readings, OcppSlotUtc(config, k + 1)) - RegisterAt(t.readings, OcppSlotUtc(config, k));
        kw[static_cast<size_t>(k - k0)] += std::max(wh, 0.0) / 1000.0 / hours_per_slot;
      }
    }
  return kw;
}

void WriteOcppCommit(const FleetConfig& config, const std::string& state_dir, int station, int64_t k,
                     const std::vector<double>& x_kw) {
  charger::Commit commit;
  commit.start_utc = OcppSlotUtc(config, k);
  commit.slot_seconds = config.chargers.slot_seconds;
  commit.x_kw = x_kw;
  charger::WriteCommit(charger::CommitPath(state_dir, station), commit);
}

}  // namespace pevsched
