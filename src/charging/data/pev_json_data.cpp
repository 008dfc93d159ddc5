// The JSON half of pev_data.hpp: TOU tariffs and EV specs, read with the strict ConfigNode so
// an error names the file, the line and the key.
#include <chrono>
#include <cstdio>

#include <fmt/format.h>

#include "config/config_node.hpp"
#include "charging/data/pev_data.hpp"

namespace pevsched {
namespace {

// "05-01" or "4-30" (acnportal writes both).
void ReadMonthDay(const ConfigNode& node, const std::string& key, int* month, int* day) {
  const std::string s = node.String(key);
  int used = 0;
  const bool parsed = std::sscanf(s.c_str(), "%d-%d%n", month, day, &used) == 2 &&
                      used == static_cast<int>(s.size());
  // 2020 is a leap year, so 02-29 is accepted.
  const std::chrono::year_month_day ymd{std::chrono::year{2020}, std::chrono::month(static_cast<unsigned>(*month)),
                                        std::chrono::day(static_cast<unsigned>(*day))};
  if (!parsed || *month < 1 || *day < 1 || !ymd.ok())
    node.Fail(key, "expected a month and day 'MM-DD', got '" + s + "'");
}

TouSchedule ReadSchedule(const ConfigNode& s) {
  TouSchedule e;
  e.id = s.String("id");
  ReadMonthDay(s, "effective_start", &e.start_month, &e.start_day);
  ReadMonthDay(s, "effective_end", &e.end_month, &e.end_day);
  const std::string mask = s.String("dow_mask");
  if (mask == "ALL") e.days = DayMask::kAll;
  else if (mask == "WEEKDAYS") e.days = DayMask::kWeekdays;
  else if (mask == "WEEKENDS") e.days = DayMask::kWeekends;
  else s.Fail("dow_mask", "expected ALL, WEEKDAYS or WEEKENDS, got '" + mask + "'");
  e.period_start_h = s.Doubles("times");
  e.price_per_kwh = s.Doubles("tariffs");
  if (e.period_start_h.empty() || e.period_start_h[0] != 0.0)
    s.Fail("times", "expected period start hours beginning with 0");
  for (size_t k = 1; k < e.period_start_h.size(); ++k)
    if (!(e.period_start_h[k] > e.period_start_h[k - 1]) || !(e.period_start_h[k] < 24.0))
      s.Fail("times", "expected ascending hours in [0, 24)");
  if (e.price_per_kwh.size() != e.period_start_h.size())
    s.Fail("tariffs", fmt::format("expected one price per period ({}), got {}", e.period_start_h.size(),
                                  e.price_per_kwh.size()));
  e.demand_charge_per_kw = s.Double("demand_charge", 0.0);
  return e;
}

}  // namespace

TouTariff LoadTouTariff(const std::string& path, const std::string& name) {
  const ConfigNode root = ConfigNode::Load(path, {});
  TouTariff t;
  t.name = name;
  t.file = path;
  for (const ConfigNode& s : root.Items("schedule")) t.schedules.push_back(ReadSchedule(s));
  if (t.schedules.empty()) root.Fail("schedule", "expected at least one schedule");
  // Every date must be priced, or a horizon could meet a slot without a price.
  for (unsigned m = 1; m <= 12; ++m) {
    const unsigned last = static_cast<unsigned>(
        std::chrono::year_month_day_last{std::chrono::year{2020}, std::chrono::month_day_last{std::chrono::month{m}}}.day());
    for (unsigned d = 1; d <= last; ++d)
      for (bool weekend : {false, true}) {
        bool covered = false;
        for (const TouSchedule& s : t.schedules) covered = covered || TouScheduleMatches(s, m, d, weekend);
        if (!covered)
          root.Fail("schedule", fmt::format("expected a schedule for every date, none covers {:02d}-{:02d} on {}",
                                            m, d, weekend ? "weekends" : "weekdays"));
      }
  }
  return t;
}

std::vector<EvModel> LoadEvModels(const std::string& path) {
  const ConfigNode root = ConfigNode::Load(path, {});
  std::vector<EvModel> models;
  for (const auto& kv : root.yaml()) {
    EvModel m;
    m.name = kv.first.as<std::string>();
    const ConfigNode spec = root.Child(m.name);
    m.registrations = spec.Double("number_of_registrations");
    m.battery_kwh = spec.Double("battery_capacity");
    m.max_ac_kw = spec.Double("max_ac_charge_power");
    if (!(m.registrations > 0)) spec.Fail("number_of_registrations", "expected a number > 0");
    if (!(m.battery_kwh > 0)) spec.Fail("battery_capacity", "expected a capacity > 0 (kWh)");
    if (!(m.max_ac_kw > 0)) spec.Fail("max_ac_charge_power", "expected a power > 0 (kW)");
    if (m.name.find_first_of(",\"\n") != std::string::npos)
      root.Fail(m.name, "expected a model name without commas or quotes (it goes into the sessions CSV)");
    models.push_back(m);
  }
  if (models.empty()) root.Fail("", "expected at least one EV model");
  return models;
}

}  // namespace pevsched
