#include "forecast/arrival_forecast.hpp"

#include <algorithm>
#include <numeric>

#include "pev/state/charging.hpp"

namespace pevsched {
namespace {

// The first slot at which `station` is free after k, from what is known at k: the declared
// departure of the EV plugged in at k (a session that arrived by k), else k + 1.
int64_t FreeFrom(const std::vector<Session>& sessions, int station, int64_t k) {
  int64_t free = k + 1;
  for (const Session& s : sessions)
    if (s.station == station && s.arrival_slot <= k && s.departure_slot > k) free = std::max(free, s.departure_slot);
  return free;
}

// lambda(a): expected candidate arrivals at one station in absolute slot a.
double ArrivalRate(const ArrivalForecastInputs& in, int64_t a) {
  const LocalTime t = in.clock.At(a);
  const ElaadDistributions& e = in.data->elaad;
  const KindCurves& curves = t.IsWeekend() ? e.arrival_weekend : e.arrival_weekday;
  const int kind = curves.KindIndex(in.site->charger_kind);
  if (kind < 0) return 0.0;  // no arrivals that day at this kind of charger
  const std::vector<double>& curve = curves.values[kind];
  const double total = std::accumulate(curve.begin(), curve.end(), 0.0);
  const int row = t.SlotOfDay();
  if (total <= 0.0 || row >= static_cast<int>(curve.size())) return 0.0;
  return in.site->arrivals_per_day * curve[row] / total;
}

// The registration-weighted mean of the power an EV draws at this station.
double MeanPowerKw(const FleetData& data, const StationSpec& spec) {
  double weight = 0.0, sum = 0.0;
  for (const EvModel& m : data.ev_models) {
    Session probe;
    probe.max_power_kw = m.max_ac_kw;
    weight += m.registrations;
    sum += m.registrations * SessionPowerLimitKw(probe, spec);
  }
  return weight > 0.0 ? sum / weight : 0.0;
}

}  // namespace

double ExceedanceMean(const std::vector<double>& v) {
  if (v.size() < 2) return v.empty() ? 0.0 : v[0];
  double area = 0.0;
  for (size_t p = 0; p + 1 < v.size(); ++p) area += 0.5 * (v[p] + v[p + 1]);
  return area / static_cast<double>(v.size() - 1);
}

std::vector<double> ForecastUnseenLoadKw(const ArrivalForecastInputs& in, const std::vector<Session>& sessions,
                                         int64_t k, int slots) {
  std::vector<double> load(static_cast<size_t>(std::max(slots, 0)), 0.0);
  const ElaadDistributions& e = in.data->elaad;
  const int energy_kind = e.energy_kwh.KindIndex(in.site->charger_kind);
  if (energy_kind < 0 || slots <= 1) return load;
  const double energy_kwh = ExceedanceMean(e.energy_kwh.values[energy_kind]);
  std::vector<double> rate(load.size(), 0.0);  // lambda at k + t, the same for every station
  for (int t = 1; t < slots; ++t) rate[t] = ArrivalRate(in, k + t);
  for (int i = 0; i < static_cast<int>(in.stations->size()); ++i) {
    const StationSpec& spec = (*in.stations)[i];
    const double power = MeanPowerKw(*in.data, spec);
    if (power <= 0.0) continue;
    const double charging_slots = energy_kwh / (spec.eta * power * kSlotHours);
    const int64_t free = FreeFrom(sessions, i, k);
    double seen = 0.0;  // probability the station's next EV has already come
    for (int64_t a = free; a < k + slots; ++a) {
      const double q = std::clamp(rate[a - k], 0.0, 1.0) * (1.0 - seen);
      seen += q;
      for (int64_t u = a; u < k + slots && static_cast<double>(u - a) < charging_slots; ++u)
        load[u - k] += q * power * std::min(charging_slots - static_cast<double>(u - a), 1.0);
    }
  }
  return load;
}

double ForecastCongestion(double forecast_kw, double available_kw) {
  if (forecast_kw <= 0.0) return 0.0;
  if (available_kw <= 0.0) return 1.0;
  return std::min(forecast_kw / available_kw, 1.0);
}

}  // namespace pevsched
