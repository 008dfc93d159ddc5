#pragma once
// P(t), the power on offer for EV charging: the transformer rating minus the households' base
// load (docs/design.md §3.2). Pure functions of FleetData.
#include <cstdint>
#include <string>
#include <vector>

#include "charging/model/fleet_data.hpp"
#include "charging/model/scenario_clock.hpp"

namespace pevsched {

struct GridSupplyOptions {
  double transformer_kw = 250.0;
  // Households on the feeder. Household h reads house column h mod H (H = 25 shipped) shifted
  // floor(h / H) days earlier, so reused profiles do not peak in lockstep.
  int households = 25;

  bool IsValid(std::string* error) const;
};

// The data-year key of local time t: the 15-min slot of the same month, day and time in
// loads.year (Feb 29 reads Feb 28).
int64_t HouseLoadKey(const HouseLoads& loads, const LocalTime& t);

// Sum of the households' base load at absolute slot `slot` (kW). The shipped weeks are
// wrapped (KeyedBlocks) for dates outside them.
double BaseLoadKw(const HouseLoads& loads, int households, const ScenarioClock& clock, int64_t slot);

// P = transformer_kw - base load (kW); may be negative when the houses alone overload it.
double AvailablePowerKw(const GridSupplyOptions& grid, const HouseLoads& loads,
                        const ScenarioClock& clock, int64_t slot);

// UTC seconds since the epoch at the start of absolute slot `slot` (the local clock is
// Amsterdam's, pev/scenario/scenario_clock.hpp).
double SlotStartUtcS(const ScenarioClock& clock, int64_t slot);

// The grid signal on slots k..k+T-1 (docs/openadr.md "From events to slots").
SlotSignal SignalOnSlots(const LoadedSignal& signal, const ScenarioClock& clock, int64_t k, int T);

// P(k..k+T-1), the one rule every horizon and the day's scoring use: the signalled import cap
// with grid.signals: openadr3 (data.grid_signal enabled), else AvailablePowerKw.
std::vector<double> SupplyKw(const GridSupplyOptions& grid, const FleetData& data, const ScenarioClock& clock,
                             int64_t k, int T);

}  // namespace pevsched
