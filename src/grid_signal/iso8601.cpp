#include "grid_signal/iso8601.hpp"

#include <chrono>
#include <cmath>
#include <cstdio>

#include <fmt/format.h>

namespace pevsched {
namespace {

bool Fail(std::string* error, const std::string& why) {
  if (error) *error = why;
  return false;
}

bool IsDigit(char c) { return c >= '0' && c <= '9'; }

// A decimal number at text[*pos] (digits, optionally '.' or ',' and digits); advances *pos.
bool ReadNumber(const std::string& text, size_t* pos, double* value, bool* fractional) {
  const size_t begin = *pos;
  while (*pos < text.size() && IsDigit(text[*pos])) ++*pos;
  *fractional = false;
  if (*pos < text.size() && (text[*pos] == '.' || text[*pos] == ',')) {
    *fractional = true;
    ++*pos;
    const size_t digits = *pos;
    while (*pos < text.size() && IsDigit(text[*pos])) ++*pos;
    if (*pos == digits) return false;
  }
  if (*pos == begin || text[begin] == '.' || text[begin] == ',') return false;
  std::string number = text.substr(begin, *pos - begin);
  for (char& c : number)
    if (c == ',') c = '.';
  if (number.size() > 20) return false;  // beyond any horizon; also keeps stod in range
  *value = std::stod(number);
  return true;
}

// Exactly `n` digits at text[pos].
bool Digits(const std::string& text, size_t pos, size_t n, int* value) {
  if (pos + n > text.size()) return false;
  *value = 0;
  for (size_t i = 0; i < n; ++i) {
    if (!IsDigit(text[pos + i])) return false;
    *value = *value * 10 + (text[pos + i] - '0');
  }
  return true;
}

}  // namespace

bool ParseIsoDuration(const std::string& text, double* seconds, std::string* error) {
  const std::string expected = "expected an ISO 8601 duration such as PT15M or P1DT2H, got '" + text + "'";
  if (text.size() < 3 || text[0] != 'P') return Fail(error, expected);
  // The designators in the order they may appear, with their length in seconds.
  struct Unit {
    char letter;
    bool time_part;
    double seconds;
  };
  // Years and months count only when zero: openleadr-vtn writes every duration in full,
  // "P0Y0M0DT2H0M0S".
  static constexpr Unit kUnits[] = {{'Y', false, 0.0},      {'M', false, 0.0},  {'W', false, 604800.0},
                                    {'D', false, 86400.0},  {'H', true, 3600.0}, {'M', true, 60.0},
                                    {'S', true, 1.0}};
  size_t pos = 1, next_unit = 0;
  bool in_time = false, any = false, last_was_fraction = false;
  double total = 0.0;
  while (pos < text.size()) {
    if (text[pos] == 'T') {
      if (in_time || pos + 1 == text.size()) return Fail(error, expected);
      in_time = true;
      ++pos;
      while (next_unit < std::size(kUnits) && !kUnits[next_unit].time_part) ++next_unit;
      continue;
    }
    if (last_was_fraction) return Fail(error, expected + " (only the last part may have a fraction)");
    double value = 0.0;
    bool fractional = false;
    if (!ReadNumber(text, &pos, &value, &fractional) || pos >= text.size()) return Fail(error, expected);
    const char letter = text[pos++];
    if (!in_time && (letter == 'Y' || letter == 'M') && value != 0.0)
      return Fail(error, expected + " (years and months have no fixed length)");
    size_t u = next_unit;
    while (u < std::size(kUnits) && (kUnits[u].letter != letter || kUnits[u].time_part != in_time)) ++u;
    if (u == std::size(kUnits)) return Fail(error, expected);
    next_unit = u + 1;
    total += value * kUnits[u].seconds;
    any = true;
    last_was_fraction = fractional;
  }
  if (!any || !std::isfinite(total)) return Fail(error, expected);
  *seconds = total;
  return true;
}

bool ParseIsoDateTime(const std::string& text, double* unix_s, std::string* error) {
  const std::string expected =
      "expected a date-time YYYY-MM-DDTHH:MM:SS with Z or an offset such as +02:00, got '" + text + "'";
  int y = 0, mo = 0, d = 0, h = 0, mi = 0, s = 0;
  if (!Digits(text, 0, 4, &y) || text.size() < 20 || text[4] != '-' || !Digits(text, 5, 2, &mo) ||
      text[7] != '-' || !Digits(text, 8, 2, &d) || (text[10] != 'T' && text[10] != 't' && text[10] != ' ') ||
      !Digits(text, 11, 2, &h) || text[13] != ':' || !Digits(text, 14, 2, &mi) || text[16] != ':' ||
      !Digits(text, 17, 2, &s))
    return Fail(error, expected);
  using namespace std::chrono;
  const year_month_day ymd{year{y}, month{static_cast<unsigned>(mo)}, day{static_cast<unsigned>(d)}};
  if (!ymd.ok() || h > 23 || mi > 59 || s > 60) return Fail(error, expected + " (no such date or time)");
  size_t pos = 19;
  double fraction = 0.0;
  if (pos < text.size() && text[pos] == '.') {
    size_t end = pos + 1;
    while (end < text.size() && IsDigit(text[end])) ++end;
    if (end == pos + 1 || end - pos > 10) return Fail(error, expected);
    // Digits after the point, read one by one (a std::string sum here trips g++ 12's -Wrestrict).
    for (size_t i = end; i-- > pos + 1;) fraction = (fraction + (text[i] - '0')) / 10.0;
    pos = end;
  }
  int offset_min = 0;
  if (pos < text.size() && (text[pos] == 'Z' || text[pos] == 'z') && pos + 1 == text.size()) {
    offset_min = 0;
  } else if (pos + 6 == text.size() && (text[pos] == '+' || text[pos] == '-') && text[pos + 3] == ':') {
    int oh = 0, om = 0;
    if (!Digits(text, pos + 1, 2, &oh) || !Digits(text, pos + 4, 2, &om) || oh > 23 || om > 59)
      return Fail(error, expected);
    offset_min = (text[pos] == '-' ? -1 : 1) * (oh * 60 + om);
  } else {
    return Fail(error, expected);
  }
  const int64_t days = sys_days{ymd}.time_since_epoch().count();
  *unix_s = static_cast<double>(days * 86400 + h * 3600 + mi * 60 + s - offset_min * 60) + fraction;
  return true;
}

std::string FormatIsoDateTime(int64_t unix_s) {
  using namespace std::chrono;
  const int64_t days = (unix_s >= 0 ? unix_s : unix_s - 86399) / 86400;
  const int64_t rest = unix_s - days * 86400;
  const year_month_day ymd{sys_days{std::chrono::days{days}}};
  return fmt::format("{:04}-{:02}-{:02}T{:02}:{:02}:{:02}Z", static_cast<int>(ymd.year()),
                     static_cast<unsigned>(ymd.month()), static_cast<unsigned>(ymd.day()), rest / 3600,
                     rest / 60 % 60, rest % 60);
}

}  // namespace pevsched
