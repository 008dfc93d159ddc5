#pragma once
// The real data a fleet scenario is built from (config/data, see its SOURCES.md), as plain
// structs. pev_data.hpp loads them; everything else only reads them.
#include "signal_file/signal_file.hpp"
#include <cstddef>
#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace pevsched {

// The shipped series are a few weeks cut out of a year: rows keyed by consecutive integers in
// runs ("blocks"). A key inside a block maps to its row; a key outside every block wraps into
// the block before it (the first block for keys before it), modulo that block's length. The
// blocks are whole days, so the wrap keeps the time of day.
struct KeyedBlocks {
  struct Block {
    int64_t first_key = 0;
    int64_t length = 0;
    size_t first_row = 0;
  };
  std::vector<Block> blocks;  // ascending first_key

  // Registers the next row; keys must ascend. Returns false if `key` is not above the last.
  bool Append(int64_t key);
  size_t rows() const;
  bool empty() const { return blocks.empty(); }
  // Requires !empty().
  size_t RowOf(int64_t key) const;
};

// NL day-ahead prices; key = UTC hours since 1970-01-01T00:00Z.
struct DayAheadPrices {
  KeyedBlocks index;
  std::vector<double> eur_per_mwh;
};

// Household base loads; key = 15-min slot of `year` (slot 0 = Jan 1 00:00 local).
struct HouseLoads {
  int year = 2019;
  KeyedBlocks index;
  std::vector<std::string> houses;  // column names
  std::vector<double> kw;           // row-major: rows x houses

  double At(size_t row, size_t house) const { return kw[row * houses.size() + house]; }
};

enum class DayMask { kAll, kWeekdays, kWeekends };

// One entry of a TOU tariff's `schedule[]`: dates from (start_month, start_day) to
// (end_month, end_day) inclusive, wrapping over New Year when the start is later than the end.
struct TouSchedule {
  std::string id;
  int start_month = 1, start_day = 1, end_month = 12, end_day = 31;
  DayMask days = DayMask::kAll;
  std::vector<double> period_start_h;  // hour of day where each period starts, ascending, [0] = 0
  std::vector<double> price_per_kwh;   // the tariffs' currency ($) per kWh
  double demand_charge_per_kw = 0.0;   // not part of the horizon cost; kept for KPIs
};

// Whether schedule s applies on that date (month 1-12, day 1-31) and kind of day.
bool TouScheduleMatches(const TouSchedule& s, unsigned month, unsigned day, bool weekend);

struct TouTariff {
  std::string name;
  std::string file;
  std::vector<TouSchedule> schedules;  // file order; the first that matches a date applies
};

// A curve per charger kind (private, public, workplace), one column each.
struct KindCurves {
  std::vector<std::string> kinds;
  std::vector<std::vector<double>> values;  // values[kind][row]

  int KindIndex(const std::string& kind) const;  // -1 if absent
};

// ElaadNL's published distributions.
struct ElaadDistributions {
  KindCurves arrival_weekday;  // percent of arrivals per 15-min of the day (96 rows)
  KindCurves arrival_weekend;  // the same for Saturdays and Sundays (no workplace column)
  // Exceedance tables: row p = 0..100 is the value that p % of sessions reach or exceed.
  KindCurves energy_kwh;
  KindCurves connection_h;
  // time_of_stay_given_arrival_hour: [arrival hour 0..23][bucket], bucket k = [10k, 10k+10) min.
  std::vector<std::vector<double>> stay_weight;
  int stay_bucket_minutes = 10;
};

struct EvModel {
  std::string name;
  double registrations = 0.0;
  double battery_kwh = 0.0;
  double max_ac_kw = 0.0;
};

inline constexpr const char* kDayAheadTariff = "nl_day_ahead";

struct FleetData {
  DayAheadPrices day_ahead;
  std::map<std::string, TouTariff> tou;  // by tariff name (config's data.tariffs keys)
  HouseLoads house_loads;
  ElaadDistributions elaad;
  std::vector<EvModel> ev_models;  // in the JSON's order
  LoadedSignal grid_signal;        // grid.signals: openadr3 (docs/openadr.md)

  bool HasTariff(const std::string& name) const {
    return name == kDayAheadTariff || tou.count(name) != 0 || (name == kGridSignalTariff && grid_signal.enabled);
  }
};

}  // namespace pevsched
