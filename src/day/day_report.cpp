#include "day/day_report.hpp"

#include <set>

#include <fmt/format.h>

#include "charging/scenario/grid_power.hpp"
#include "charging/scenario/tariff.hpp"

namespace pevsched {
namespace {

// Empty when the schedule was not computed, so the column exists in every file.
std::string FleetKw(const DaySchedule* s, int t) {
  return s ? fmt::format("{:.6g}", s->FleetPowerKw(t)) : "";
}

std::vector<double> DeliveredOrEmpty(const DaySchedule* s, size_t sessions) {
  return s ? s->DeliveredBySession(sessions) : std::vector<double>();
}

std::string Delivered(const std::vector<double>& delivered, int j) {
  return delivered.empty() ? "" : fmt::format("{:.6g}", delivered[j]);
}

}  // namespace

nlohmann::json KpisJson(const FleetConfig& config, const DayKpis& k, std::optional<double> offline_cost,
                        std::optional<double> max_deliverable_kwh) {
  nlohmann::json j = {
      {"sessions_departed", k.sessions_departed},
      {"energy_requested_kwh", k.energy_requested_kwh},
      {"energy_delivered_kwh", k.energy_delivered_kwh},
      {"energy_delivered_share", k.energy_delivered_share},
      {"unmet_energy_kwh", k.unmet_energy_kwh},
      {"sessions_fully_served_share", k.sessions_fully_served_share},
      {"sessions_short", k.sessions_short},
      {"shortfall_share_median", k.shortfall_share_median},
      {"shortfall_share_p95", k.shortfall_share_p95},
      {"shortfall_share_max", k.shortfall_share_max},
      {"sessions_open_at_end", k.sessions_open},
      {"energy_delivered_open_kwh", k.energy_delivered_open_kwh},
      {"energy_delivered_in_window_kwh", k.energy_delivered_in_window_kwh},
      {GridErrorKey(config), k.grid_error_kw_slots},
      {"energy_cost_eur", k.energy_cost_eur},
      {"energy_drawn_kwh", k.energy_drawn_kwh},
      {"peak_kw", k.peak_kw},
      {"day_cost_eur", k.day_cost_eur}};
  if (offline_cost) {
    j["offline_optimal_cost_eur"] = *offline_cost;
    j["cost_ratio_vs_offline"] = k.day_cost_eur / *offline_cost;
  }
  if (max_deliverable_kwh)  // 1 when nothing could be delivered (and so nothing was)
    j["delivered_vs_max_share"] =
        *max_deliverable_kwh > 0 ? k.energy_delivered_in_window_kwh / *max_deliverable_kwh : 1.0;
  return j;
}

std::string BaselinesLine(const nlohmann::json& summary) {
  const std::pair<const char*, nlohmann::json::json_pointer> schedules[] = {
      {"uncontrolled", "/baselines/uncontrolled"_json_pointer},
      {"centralised MPC", "/baselines/centralised_mpc"_json_pointer},
      {"offline", "/offline"_json_pointer}};
  std::string out;
  for (const auto& [name, at] : schedules) {
    if (!summary.contains(at)) continue;
    const nlohmann::json& k = summary.at(at);
    out += fmt::format("{}{} delivered {:.1f} kWh, fully served {:.1f} %, cost {:.2f} EUR", out.empty() ? "" : "; ", name,
                       k.at("energy_delivered_in_window_kwh").get<double>(),
                       100.0 * k.at("sessions_fully_served_share").get<double>(), k.at("day_cost_eur").get<double>());
  }
  return "baselines: " + (out.empty() ? "none computed" : out);
}

std::string DayCsv(const FleetInputs& in, const DayProblem& day, const DaySchedules& s) {
  const DaySchedule& f = *s.fleet;
  std::set<std::string> tariffs;
  for (const StationSpec& spec : in.config.station_specs) tariffs.insert(spec.tariff);
  std::string out = "slot,local_time,available_kw,fleet_kw,uncontrolled_kw,centralised_mpc_kw,offline_kw";
  for (const std::string& name : tariffs) out += ",price_" + name + "_per_kwh";
  for (int i = 0; i < f.stations; ++i) out += fmt::format(",station_{}_kw", i);
  // grid.signals: openadr3: where each slot's P(t) and grid price came from (docs/openadr.md).
  const bool signalled = in.data.grid_signal.enabled;
  const SlotSignal signal = signalled ? SignalOnSlots(in.data.grid_signal, in.config.clock, f.first_slot, f.slots)
                                      : SlotSignal{};
  if (signalled) out += ",signal_cap_source,signal_cap_event,signal_price_event";
  for (const auto& peer : s.peers) out += ",peer_" + peer.first + "_kw";
  out += "\n";
  for (int t = 0; t < f.slots; ++t) {
    const int64_t k = f.first_slot + t;
    const LocalTime lt = in.config.clock.At(k);
    out += fmt::format("{},{},{:.6g},{},{},{},{}", k, FormatLocalTime(lt), day.problem.b[t], FleetKw(&f, t),
                       FleetKw(s.uncontrolled, t), FleetKw(s.centralised_mpc, t), FleetKw(s.offline, t));
    for (const std::string& name : tariffs)
      out += fmt::format(",{:.6g}", PricePerKwh(in.data, name, in.config.clock, k));
    for (int i = 0; i < f.stations; ++i) out += fmt::format(",{:.6g}", f.power_kw(i, t));
    if (signalled)
      out += fmt::format(",{},{},{}", CapSourceName(signal.cap_source[t]), signal.cap_event[t], signal.price_event[t]);
    for (const auto& peer : s.peers) out += fmt::format(",{}", FleetKw(peer.second, t));
    out += "\n";
  }
  return out;
}

std::string DaySessionsCsv(const FleetInputs& in, const DayProblem& day, const DaySchedules& s) {
  std::string out =
      "session,station,ev_model,arrival_slot,departure_slot,departed,requested_kwh,delivered_kwh,unmet_kwh,"
      "uncontrolled_delivered_kwh,centralised_mpc_delivered_kwh,offline_delivered_kwh";
  for (const auto& peer : s.peers) out += ",peer_" + peer.first + "_delivered_kwh";
  out += "\n";
  const size_t n = in.sessions.size();
  const std::vector<double> got = s.fleet->DeliveredBySession(n);
  const std::vector<double> unc = DeliveredOrEmpty(s.uncontrolled, n), mpc = DeliveredOrEmpty(s.centralised_mpc, n),
                            off = DeliveredOrEmpty(s.offline, n);
  std::vector<std::vector<double>> peers;
  for (const auto& peer : s.peers) peers.push_back(DeliveredOrEmpty(peer.second, n));
  const int64_t end = s.fleet->last_slot() + 1;
  for (int j : day.session_of_agent) {
    const Session& e = in.sessions[j];
    const bool departed = e.departure_slot <= end;
    out += fmt::format("{},{},{},{},{},{},{:.6g},{:.6g},{},{},{},{}", j, e.station, e.ev_model, e.arrival_slot,
                       e.departure_slot, departed ? 1 : 0, e.energy_kwh, got[j],
                       departed ? fmt::format("{:.6g}", e.energy_kwh - got[j]) : "",
                       Delivered(unc, j), Delivered(mpc, j), Delivered(off, j));
    for (const std::vector<double>& peer : peers) out += fmt::format(",{}", Delivered(peer, j));
    out += "\n";
  }
  return out;
}

}  // namespace pevsched
