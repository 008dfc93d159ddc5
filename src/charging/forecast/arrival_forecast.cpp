#include "charging/forecast/arrival_forecast.hpp"

#include <algorithm>
#include <numeric>
#include <utility>

#include "charging/state/charging.hpp"

namespace pevsched {
namespace {

constexpr int kQuantiles = 20;  // energy (and connection-time) tables read at 20 equal shares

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

// The stays an EV arriving in `hour` may have, in slots, with their weights: the config's stay
// model, each 10-min bucket (or 5 % of the connection-time table) at its middle.
std::vector<std::pair<double, double>> Stays(const ArrivalForecastInputs& in, int hour) {
  const ElaadDistributions& e = in.data->elaad;
  std::vector<std::pair<double, double>> stays;
  if (in.site->stay_model == StayModel::kConnectionTime) {
    const int kind = e.connection_h.KindIndex(in.site->charger_kind);
    if (kind < 0) return stays;
    for (int q = 0; q < kQuantiles; ++q) {
      const double hours = SampleExceedance(e.connection_h.values[kind], (q + 0.5) / kQuantiles);
      stays.push_back({1.0, std::max(hours * 60.0 / kSlotMinutes, 1.0)});
    }
    return stays;
  }
  if (hour >= static_cast<int>(e.stay_weight.size())) return stays;
  for (size_t b = 0; b < e.stay_weight[hour].size(); ++b)
    if (e.stay_weight[hour][b] > 0.0)
      stays.push_back({e.stay_weight[hour][b], std::max((b + 0.5) * e.stay_bucket_minutes / kSlotMinutes, 1.0)});
  return stays;
}

// What an EV arriving in `hour` asks on average, capped as the sampler caps it (by its battery
// and by what its stay allows at min(charger, EV) power), and the mean power it draws.
struct ArrivalDemand {
  double energy_kwh = 0.0;
  double power_kw = 0.0;
};

ArrivalDemand ExpectedDemand(const ArrivalForecastInputs& in, const StationSpec& spec, int hour) {
  const ElaadDistributions& e = in.data->elaad;
  const std::vector<double>& energy = e.energy_kwh.values[e.energy_kwh.KindIndex(in.site->charger_kind)];
  std::vector<double> wanted(kQuantiles);
  for (int q = 0; q < kQuantiles; ++q) wanted[q] = SampleExceedance(energy, (q + 0.5) / kQuantiles);
  const std::vector<std::pair<double, double>> stays = Stays(in, hour);
  double stay_weight = 0.0;
  for (const auto& [w, slots] : stays) stay_weight += w;
  ArrivalDemand d;
  double model_weight = 0.0;
  for (const EvModel& m : in.data->ev_models) {
    Session probe;
    probe.max_power_kw = m.max_ac_kw;
    const double power = SessionPowerLimitKw(probe, spec);
    double mean = 0.0;
    for (const auto& [w, slots] : stays)
      for (double want : wanted) mean += w * std::min({want, m.battery_kwh, spec.eta * power * slots * kSlotHours});
    model_weight += m.registrations;
    d.energy_kwh += m.registrations * (stay_weight > 0.0 ? mean / (stay_weight * kQuantiles) : 0.0);
    d.power_kw += m.registrations * power;
  }
  if (model_weight > 0.0) d.energy_kwh /= model_weight, d.power_kw /= model_weight;
  return d;
}

}  // namespace

std::vector<double> ForecastUnseenLoadKw(const ArrivalForecastInputs& in, const std::vector<Session>& sessions,
                                         int64_t k, int slots) {
  std::vector<double> load(static_cast<size_t>(std::max(slots, 0)), 0.0);
  if (in.data->elaad.energy_kwh.KindIndex(in.site->charger_kind) < 0 || slots <= 1) return load;
  std::vector<double> rate(load.size(), 0.0);  // lambda at k + t, the same for every station
  for (int t = 1; t < slots; ++t) rate[t] = ArrivalRate(in, k + t);
  const StationSpec* last = nullptr;  // stations with the same charger share one table
  std::vector<ArrivalDemand> by_hour;
  for (int i = 0; i < static_cast<int>(in.stations->size()); ++i) {
    const StationSpec& spec = (*in.stations)[i];
    if (!last || last->p_max_kw != spec.p_max_kw || last->eta != spec.eta) {
      by_hour.clear();
      for (int hour = 0; hour < 24; ++hour) by_hour.push_back(ExpectedDemand(in, spec, hour));
      last = &spec;
    }
    const int64_t free = FreeFrom(sessions, i, k);
    double seen = 0.0;  // probability the station's next EV has already come
    for (int64_t a = free; a < k + slots; ++a) {
      const double q = std::clamp(rate[a - k], 0.0, 1.0) * (1.0 - seen);
      seen += q;
      const ArrivalDemand& d = by_hour[in.clock.At(a).minute_of_day / 60];
      if (d.power_kw <= 0.0) continue;
      const double charging_slots = d.energy_kwh / (spec.eta * d.power_kw * kSlotHours);
      for (int64_t u = a; u < k + slots && static_cast<double>(u - a) < charging_slots; ++u)
        load[u - k] += q * d.power_kw * std::min(charging_slots - static_cast<double>(u - a), 1.0);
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
