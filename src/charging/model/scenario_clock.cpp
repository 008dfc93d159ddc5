#include "charging/model/scenario_clock.hpp"

#include <cstdio>

#include <fmt/format.h>

namespace pevsched {
namespace {

using std::chrono::days;
using std::chrono::sys_days;

int64_t FloorDiv(int64_t a, int64_t b) { return a / b - ((a % b != 0) && ((a < 0) != (b < 0))); }

sys_days LastSunday(std::chrono::year y, std::chrono::month m) {
  return sys_days{std::chrono::year_month_weekday_last{y, m, std::chrono::Sunday[std::chrono::last]}};
}

}  // namespace

bool LocalTime::IsWeekend() const {
  const std::chrono::weekday wd{date};
  return wd == std::chrono::Saturday || wd == std::chrono::Sunday;
}

bool ParseLocalTime(const std::string& text, LocalTime* out, std::string* error) {
  int y = 0, m = 0, d = 0, hh = 0, mm = 0;
  char sep = 0;
  int used = 0;
  bool ok = false;
  if (text.size() == 10) {
    ok = std::sscanf(text.c_str(), "%4d-%2d-%2d%n", &y, &m, &d, &used) == 3 && used == 10;
  } else if (text.size() == 16) {
    ok = std::sscanf(text.c_str(), "%4d-%2d-%2d%c%2d:%2d%n", &y, &m, &d, &sep, &hh, &mm, &used) == 6 &&
         used == 16 && (sep == 'T' || sep == ' ');
  }
  const std::chrono::year_month_day ymd{std::chrono::year{y}, std::chrono::month{static_cast<unsigned>(m)},
                                        std::chrono::day{static_cast<unsigned>(d)}};
  if (!ok || !ymd.ok() || hh < 0 || hh > 23 || mm < 0 || mm > 59) {
    if (error) *error = "expected a local date 'YYYY-MM-DD' or date and time 'YYYY-MM-DDTHH:MM', got '" + text + "'";
    return false;
  }
  out->date = sys_days{ymd};
  out->minute_of_day = hh * 60 + mm;
  return true;
}

std::string FormatLocalTime(const LocalTime& t) {
  const auto ymd = t.Ymd();
  return fmt::format("{:04d}-{:02d}-{:02d}T{:02d}:{:02d}", static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()),
                     t.minute_of_day / 60, t.minute_of_day % 60);
}

int AmsterdamUtcOffsetMinutes(const LocalTime& t) {
  const auto y = t.Ymd().year();
  const sys_days begin = LastSunday(y, std::chrono::March);
  const sys_days end = LastSunday(y, std::chrono::October);
  bool summer = t.date > begin && t.date < end;
  if (t.date == begin) summer = t.minute_of_day >= 120;  // 02:00 CET jumps to 03:00 CEST
  if (t.date == end) summer = t.minute_of_day < 180;     // 03:00 CEST falls back to 02:00 CET
  return summer ? 120 : 60;
}

int64_t UtcEpochSeconds(const LocalTime& t) {
  const int64_t local_minutes =
      static_cast<int64_t>(t.date.time_since_epoch().count()) * 1440 + t.minute_of_day;
  return (local_minutes - AmsterdamUtcOffsetMinutes(t)) * 60;
}

int64_t UtcHourKey(const LocalTime& t) { return FloorDiv(UtcEpochSeconds(t) / 60, 60); }

LocalTime ScenarioClock::At(int64_t slot) const {
  const int64_t minutes = start_.minute_of_day + slot * kSlotMinutes;
  const int64_t day = FloorDiv(minutes, 1440);
  LocalTime t;
  t.date = start_.date + days{day};
  t.minute_of_day = static_cast<int>(minutes - day * 1440);
  return t;
}

}  // namespace pevsched
