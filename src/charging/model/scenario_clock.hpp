#pragma once
// Scenario time. Absolute slot 0 is a configured local date and time; slots are 15 min, the
// resolution of the shipped ElaadNL and household data. "Local" is the Netherlands' wall clock
// (CET/CEST, EU summer-time rules): the day-ahead prices are stamped in UTC and converted, the
// TOU tariffs are read by the same wall clock as if the stations were in their utility's zone.
#include <chrono>
#include <cstdint>
#include <string>

namespace pevsched {

inline constexpr int kSlotMinutes = 15;
inline constexpr int kSlotsPerDay = 24 * 60 / kSlotMinutes;
inline constexpr double kSlotHours = kSlotMinutes / 60.0;

// A local wall-clock instant at minute resolution.
struct LocalTime {
  std::chrono::sys_days date{};  // the local calendar date, as a day count
  int minute_of_day = 0;

  std::chrono::year_month_day Ymd() const { return std::chrono::year_month_day{date}; }
  bool IsWeekend() const;
  double HourOfDay() const { return minute_of_day / 60.0; }
  int SlotOfDay() const { return minute_of_day / kSlotMinutes; }
};

// Parses "YYYY-MM-DD", "YYYY-MM-DDTHH:MM" or "YYYY-MM-DD HH:MM". Returns false with *error
// saying what was expected.
bool ParseLocalTime(const std::string& text, LocalTime* out, std::string* error);
std::string FormatLocalTime(const LocalTime& t);

// Minutes to add to UTC to get Amsterdam wall-clock time at local time t: 60 (CET) or 120
// (CEST, from the last Sunday of March 02:00 to the last Sunday of October 03:00). The repeated
// October hour 02:00-02:59 is read as CEST.
int AmsterdamUtcOffsetMinutes(const LocalTime& t);

// Hours since 1970-01-01T00:00Z of the UTC hour containing local time t.
int64_t UtcHourKey(const LocalTime& t);
// Seconds since 1970-01-01T00:00Z of local time t.
int64_t UtcEpochSeconds(const LocalTime& t);

class ScenarioClock {
 public:
  ScenarioClock() = default;
  // start.minute_of_day must be a multiple of kSlotMinutes.
  explicit ScenarioClock(const LocalTime& start) : start_(start) {}

  const LocalTime& start() const { return start_; }
  // The local time at the start of absolute slot `slot` (may be negative).
  LocalTime At(int64_t slot) const;
  // The absolute slot that starts at local midnight of start date + `day` days.
  int64_t MidnightSlot(int64_t day) const {
    return day * kSlotsPerDay - start_.minute_of_day / kSlotMinutes;
  }

 private:
  LocalTime start_{};
};

}  // namespace pevsched
