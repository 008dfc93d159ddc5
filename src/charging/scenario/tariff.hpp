#pragma once
// Tariffs: the price a station pays per kWh at an absolute slot. Pure functions of FleetData.
//   nl_day_ahead: EUR/kWh = the NL day-ahead price (EUR/MWh) / 1000 of the UTC hour that
//                 contains the slot's start (15-min slots inherit their hour's price).
//   TOU tariffs:  $/kWh from the JSON: the first schedule (file order) whose date range holds
//                 the local date and whose day mask holds its weekday, then the period whose
//                 start hour is the last one <= the local hour of day (fractional: 8.5 = 08:30).
// The currencies are taken as given: stations on different tariffs pay in different units.
#include <cstdint>
#include <string>

#include "charging/model/fleet_data.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {

// NaN if no schedule matches (the loader rejects tariffs with gaps).
double TouPricePerKwh(const TouTariff& tariff, const LocalTime& t);
double DayAheadPricePerKwh(const DayAheadPrices& prices, const LocalTime& t);

// Price per kWh of `tariff` at absolute slot `slot`; NaN for an unknown tariff name.
double PricePerKwh(const FleetData& data, const std::string& tariff, const ScenarioClock& clock,
                   int64_t slot);

}  // namespace pevsched
