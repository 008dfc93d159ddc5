#include "charging/scenario/tariff.hpp"
#include "charging/scenario/grid_power.hpp"

#include <cmath>

#include <limits>

namespace pevsched {

double TouPricePerKwh(const TouTariff& tariff, const LocalTime& t) {
  const auto ymd = t.Ymd();
  const bool weekend = t.IsWeekend();
  const double hour = t.HourOfDay();
  for (const TouSchedule& s : tariff.schedules) {
    if (!TouScheduleMatches(s, static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()), weekend))
      continue;
    size_t period = 0;
    for (size_t k = 0; k < s.period_start_h.size(); ++k)
      if (s.period_start_h[k] <= hour) period = k;
    return s.price_per_kwh[period];
  }
  return std::numeric_limits<double>::quiet_NaN();
}

double DayAheadPricePerKwh(const DayAheadPrices& prices, const LocalTime& t) {
  return prices.eur_per_mwh[prices.index.RowOf(UtcHourKey(t))] / 1000.0;
}

double PricePerKwh(const FleetData& data, const std::string& tariff, const ScenarioClock& clock,
                   int64_t slot) {
  const LocalTime t = clock.At(slot);
  if (tariff == kDayAheadTariff) return DayAheadPricePerKwh(data.day_ahead, t);
  if (tariff == kGridSignalTariff && data.grid_signal.enabled) {
    // The signal's PRICE where one is in force, else the fallback tariff (docs/openadr.md).
    const double price = SignalOnSlots(data.grid_signal, clock, slot, 1).price_per_kwh[0];
    return std::isnan(price) ? PricePerKwh(data, data.grid_signal.fallback_tariff, clock, slot) : price;
  }
  const auto it = data.tou.find(tariff);
  if (it == data.tou.end()) return std::numeric_limits<double>::quiet_NaN();
  return TouPricePerKwh(it->second, t);
}

}  // namespace pevsched
