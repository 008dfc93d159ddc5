#include "charging/state/charging.hpp"

#include <algorithm>
#include <cmath>

#include "charging/model/scenario_clock.hpp"

namespace pevsched {

double SessionPowerLimitKw(const Session& session, const StationSpec& spec) {
  return std::min(spec.p_max_kw, session.max_power_kw);
}

AppliedCharge ApplyCharge(const Session* session, const StationSpec& spec, int64_t slot,
                          double planned_kw, double delivered_kwh) {
  AppliedCharge out;
  if (session == nullptr || slot < session->arrival_slot || slot >= session->departure_slot) return out;
  if (std::isnan(planned_kw) || planned_kw <= 0.0) return out;  // +inf: as fast as it can
  const double per_kw = spec.eta * kSlotHours;  // kWh stored per kW drawn over the slot
  const double room = std::max(session->energy_kwh - delivered_kwh, 0.0);
  // What the station's charger takes of the plan (rounded down in its unit), as pev-charger
  // tells it (ocpp/charging_limit.hpp).
  const double taken = spec.charger ? ocpp::TakenKw(planned_kw, *spec.charger) : planned_kw;
  out.power_kw = std::min({taken, SessionPowerLimitKw(*session, spec), room / per_kw});
  out.energy_kwh = per_kw * out.power_kw;
  return out;
}

double SessionValuePerKwh(const StationSpec& spec, int to_slot, int slots) {
  const int window = spec.departure_priority_slots > 0 ? spec.departure_priority_slots : std::max(slots, 1);
  const double sooner = static_cast<double>(std::max(window - to_slot, 0)) / window;
  return spec.unserved_eur_per_kwh * (1.0 + spec.departure_priority * sooner);
}

int SessionPluggedAt(const std::vector<Session>& sessions, int station, int64_t slot) {
  for (size_t s = 0; s < sessions.size(); ++s)
    if (sessions[s].station == station && sessions[s].arrival_slot <= slot && slot < sessions[s].departure_slot)
      return static_cast<int>(s);
  return -1;
}

}  // namespace pevsched
