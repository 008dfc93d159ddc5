#include "charging/scenario/session_sampler.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "core/noise/counter_rng.hpp"

namespace pevsched {
namespace {

constexpr uint64_t kSessionStream = 0x5E55;
enum Field : uint64_t { kArrival = 0, kStayBucket, kStayFraction, kEnergy, kEvModel };

struct Candidate {
  int64_t arrival;
  int index;
};

}  // namespace

const char* ToString(StayModel model) {
  return model == StayModel::kConnectionTime ? "connection_time" : "time_of_stay_given_arrival_hour";
}

bool ParseStayModel(const std::string& name, StayModel* out) {
  if (name == "time_of_stay_given_arrival_hour") *out = StayModel::kTimeOfStayGivenArrivalHour;
  else if (name == "connection_time") *out = StayModel::kConnectionTime;
  else return false;
  return true;
}

bool SessionSamplingOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (days < 1) return fail("sessions: days must be >= 1");
  if (arrivals_per_day < 1) return fail("sessions: arrivals_per_day must be >= 1");
  if (charger_kind.empty()) return fail("sessions: charger_kind must be given");
  return true;
}

bool CheckSamplingData(const SessionSamplingOptions& o, const FleetData& data, std::string* error) {
  auto missing = [&](const char* what, const KindCurves& c) {
    if (c.KindIndex(o.charger_kind) >= 0) return false;
    std::string kinds;
    for (const auto& k : c.kinds) kinds += (kinds.empty() ? "" : ", ") + k;
    if (error) *error = "sessions: charger_kind '" + o.charger_kind + "' has no " + what + " curve (have: " + kinds + ")";
    return true;
  };
  if (missing("weekday arrival", data.elaad.arrival_weekday)) return false;
  if (missing("energy demand", data.elaad.energy_kwh)) return false;
  if (o.stay_model == StayModel::kConnectionTime && missing("connection time", data.elaad.connection_h))
    return false;
  if (data.ev_models.empty()) {
    if (error) *error = "sessions: no EV models";
    return false;
  }
  return true;
}

int SampleIndex(const std::vector<double>& weights, double u) {
  double total = 0.0;
  for (double w : weights) total += w;
  const double target = u * total;
  double cumulative = 0.0;
  int last_positive = 0;
  for (size_t k = 0; k < weights.size(); ++k) {
    if (weights[k] <= 0.0) continue;
    last_positive = static_cast<int>(k);
    cumulative += weights[k];
    if (target < cumulative) return last_positive;
  }
  return last_positive;  // rounding left target at the very top
}

double SampleExceedance(const std::vector<double>& v, double u) {
  const double p = std::clamp(u, 0.0, 1.0) * static_cast<double>(v.size() - 1);
  const size_t lo = std::min(static_cast<size_t>(p), v.size() - 2);
  const double frac = p - static_cast<double>(lo);
  return v[lo] + frac * (v[lo + 1] - v[lo]);
}

std::vector<Session> SampleSessions(const SessionSamplingOptions& o, const FleetData& data,
                                    const std::vector<StationSpec>& stations,
                                    const ScenarioClock& clock) {
  const ElaadDistributions& e = data.elaad;
  std::vector<double> registrations;
  for (const EvModel& m : data.ev_models) registrations.push_back(m.registrations);
  const int energy_kind = e.energy_kwh.KindIndex(o.charger_kind);
  const int connection_kind = e.connection_h.KindIndex(o.charger_kind);

  std::vector<Session> sessions;
  for (int i = 0; i < static_cast<int>(stations.size()); ++i) {
    auto draw = [&](int64_t day, int candidate, Field field) {
      return ToOpenUnit(HashCounter(o.seed, static_cast<uint64_t>(i), static_cast<uint64_t>(day),
                                    static_cast<uint64_t>(candidate), field, kSessionStream));
    };
    int64_t occupied_until = std::numeric_limits<int64_t>::min();
    for (int64_t day = 0; day < o.days; ++day) {
      const int64_t midnight = clock.MidnightSlot(day);
      const bool weekend = clock.At(midnight).IsWeekend();
      const KindCurves& curves = weekend ? e.arrival_weekend : e.arrival_weekday;
      const int kind = curves.KindIndex(o.charger_kind);
      if (kind < 0) continue;  // no arrival curve that day (workplaces on weekends)
      std::vector<Candidate> candidates;
      for (int c = 0; c < o.arrivals_per_day; ++c)
        candidates.push_back({midnight + SampleIndex(curves.values[kind], draw(day, c, kArrival)), c});
      std::sort(candidates.begin(), candidates.end(), [](const Candidate& a, const Candidate& b) {
        return a.arrival != b.arrival ? a.arrival < b.arrival : a.index < b.index;
      });
      for (const Candidate& c : candidates) {
        if (c.arrival < 0 || c.arrival < occupied_until) continue;
        int64_t stay_slots = 0;
        if (o.stay_model == StayModel::kConnectionTime) {
          const double hours = SampleExceedance(e.connection_h.values[connection_kind], draw(day, c.index, kStayBucket));
          stay_slots = std::llround(hours * 60.0 / kSlotMinutes);
        } else {
          const int hour = clock.At(c.arrival).minute_of_day / 60;
          const int bucket = SampleIndex(e.stay_weight[hour], draw(day, c.index, kStayBucket));
          const double minutes = (bucket + draw(day, c.index, kStayFraction)) * e.stay_bucket_minutes;
          stay_slots = std::llround(minutes / kSlotMinutes);
        }
        stay_slots = std::max<int64_t>(stay_slots, 1);
        const EvModel& ev = data.ev_models[SampleIndex(registrations, draw(day, c.index, kEvModel))];
        const StationSpec& spec = stations[i];
        const double power_kw = std::min(spec.p_max_kw, ev.max_ac_kw);
        const double stay_cap = spec.eta * power_kw * static_cast<double>(stay_slots) * kSlotHours;
        const double wanted = SampleExceedance(e.energy_kwh.values[energy_kind], draw(day, c.index, kEnergy));
        const double energy = std::floor(std::min({wanted, ev.battery_kwh, stay_cap}) * 1000.0) / 1000.0;
        sessions.push_back({i, c.arrival, c.arrival + stay_slots, energy, ev.battery_kwh, ev.max_ac_kw, ev.name});
        occupied_until = c.arrival + stay_slots;
      }
    }
  }
  return sessions;
}

}  // namespace pevsched
