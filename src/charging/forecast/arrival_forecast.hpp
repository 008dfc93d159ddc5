#pragma once
// The demand still to arrive (docs/day.md "Forecast arrivals", docs/design.md §3.7): what a
// horizon at k expects the EVs it has not seen to draw, from the site's arrival statistics only
// (the ElaadNL curves of config/data and the `sessions:` sampler options that describe the
// site), never from a scenario row that arrives after k. Pure maths: no files, no clock.
//
// Per station i, an EV can only arrive once the one plugged in at k (a session with arrival <= k,
// whose declared departure is known) has left. From then on, each slot a > k brings a first
// arrival with probability q_i(a) = lambda(a) * (1 - sum of q_i before a), lambda(a) =
// arrivals_per_day * curve(slot of day of a) / sum(curve), the weekday or weekend curve of the
// charger kind (none: no arrivals that day, workplaces at weekends). At most one more EV per
// station is expected within the horizon: the evening's stays are long.
// Such an EV asks for the mean energy the sampler would give one arriving in that hour (the
// energy-demand table capped by the EV's battery and by what its stay allows at min(charger, EV
// AC limit), averaged over the EV models by registrations, the stays of the config's stay model
// and the energy table), and, charged as fast as it can from arrival (the uncontrolled
// profile), draws the mean of min(charger, EV AC limit) for energy / (eta * power * slot_h)
// slots, the last one in part.
// The forecast load at slot k + t is the sum over stations of the expected draw.
#include <cstdint>
#include <vector>

#include "charging/model/fleet_data.hpp"
#include "charging/model/fleet_types.hpp"
#include "charging/model/scenario_clock.hpp"
#include "charging/scenario/session_sampler.hpp"

namespace pevsched {

struct ArrivalForecastInputs {
  const FleetData* data = nullptr;
  const SessionSamplingOptions* site = nullptr;  // charger_kind and arrivals_per_day
  const std::vector<StationSpec>* stations = nullptr;
  ScenarioClock clock;
};

// Expected kW drawn at slots k .. k + slots - 1 by EVs arriving after k (entry 0 is always 0).
// Only sessions with arrival_slot <= k are read. Requires CheckSamplingData for the site.
std::vector<double> ForecastUnseenLoadKw(const ArrivalForecastInputs& in, const std::vector<Session>& sessions,
                                         int64_t k, int slots);

// How the forecast hedges the horizon (fleet.forecast_*; both may act together):
//   reserve: b(t) = P(k + t) - reserve_share * forecast(t), capacity kept back for the unseen EVs;
//   price: every station's price at slot t rises by congestion_eur_per_kwh * u(t), u(t) =
//     min(forecast(t) / P(k + t), 1) (1 where P <= 0 and something is forecast), so energy is
//     not deferred into slots the forecast expects to be congested.
// The defaults are the best measured (docs/day.md "Forecast arrivals"): the congestion price
// alone; a reserve lost fully served sessions at every share tried.
struct ForecastHedge {
  double reserve_share = 0.0;           // in [0, 1]
  double congestion_eur_per_kwh = 0.1;  // in [0, 10], per kWh drawn
};

// u(t) above: the share of the slot's available power the forecast expects to take.
double ForecastCongestion(double forecast_kw, double available_kw);

}  // namespace pevsched
