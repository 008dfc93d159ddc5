#include "charging/scenario/grid_power.hpp"

#include <cmath>

namespace pevsched {

bool GridSupplyOptions::IsValid(std::string* error) const {
  auto fail = [&](const char* why) {
    if (error) *error = why;
    return false;
  };
  if (!(transformer_kw > 0.0) || !std::isfinite(transformer_kw))
    return fail("grid: transformer_kw must be a finite number > 0");
  if (households < 0) return fail("grid: households must be >= 0");
  return true;
}

int64_t HouseLoadKey(const HouseLoads& loads, const LocalTime& t) {
  using namespace std::chrono;
  const year_month_day ymd = t.Ymd();
  const year y{loads.year};
  day d = ymd.day();
  if (ymd.month() == February && d == day{29} && !y.is_leap()) d = day{28};
  const int64_t doy = (sys_days{y / ymd.month() / d} - sys_days{y / January / 1}).count();
  return doy * kSlotsPerDay + t.SlotOfDay();
}

double BaseLoadKw(const HouseLoads& loads, int households, const ScenarioClock& clock, int64_t slot) {
  const int64_t key = HouseLoadKey(loads, clock.At(slot));
  const size_t columns = loads.houses.size();
  double sum = 0.0;
  for (int h = 0; h < households; ++h) {
    const int64_t shift_days = h / static_cast<int64_t>(columns);
    const size_t row = loads.index.RowOf(key - shift_days * kSlotsPerDay);
    sum += loads.At(row, static_cast<size_t>(h) % columns);
  }
  return sum;
}

double AvailablePowerKw(const GridSupplyOptions& grid, const HouseLoads& loads,
                        const ScenarioClock& clock, int64_t slot) {
  return grid.transformer_kw - BaseLoadKw(loads, grid.households, clock, slot);
}

double SlotStartUtcS(const ScenarioClock& clock, int64_t slot) {
  const LocalTime t = clock.At(slot);
  const int64_t minutes = static_cast<int64_t>(t.date.time_since_epoch().count()) * 1440 + t.minute_of_day -
                          AmsterdamUtcOffsetMinutes(t);
  return static_cast<double>(minutes) * 60.0;
}

namespace {

// Slots [from, from + T) of an announced signal.
SlotSignal Slice(const SlotSignal& s, size_t from, int T) {
  auto part = [&](const auto& v) { return std::vector(v.begin() + from, v.begin() + from + T); };
  return SlotSignal{s.stale, part(s.cap_kw), part(s.price_per_kwh), part(s.cap_source), part(s.cap_event),
                    part(s.price_event)};
}

}  // namespace

SlotSignal SignalOnSlots(const LoadedSignal& signal, const ScenarioClock& clock, int64_t k, int T) {
  const int64_t from = signal.announced_from, announced = static_cast<int64_t>(signal.announced.cap_kw.size());
  if (from >= 0 && k >= from && k + T <= from + announced) return Slice(signal.announced, static_cast<size_t>(k - from), T);
  std::vector<double> starts(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) starts[t] = SlotStartUtcS(clock, k + t);
  return ExpandSignal(signal.events, signal.policy, starts, kSlotMinutes * 60.0, signal.fetched_unix_s,
                      signal.now_unix_s);
}

std::vector<double> SupplyKw(const GridSupplyOptions& grid, const FleetData& data, const ScenarioClock& clock,
                             int64_t k, int T) {
  if (data.grid_signal.enabled) return SignalOnSlots(data.grid_signal, clock, k, T).cap_kw;
  std::vector<double> out(static_cast<size_t>(T));
  for (int t = 0; t < T; ++t) out[t] = AvailablePowerKw(grid, data.house_loads, clock, k + t);
  return out;
}

}  // namespace pevsched
