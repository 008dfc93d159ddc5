#include "charging/model/fleet_data.hpp"

#include <algorithm>

namespace pevsched {

bool KeyedBlocks::Append(int64_t key) {
  if (!blocks.empty()) {
    Block& last = blocks.back();
    const int64_t next = last.first_key + last.length;
    if (key < next) return false;
    if (key == next) {
      ++last.length;
      return true;
    }
  }
  blocks.push_back({key, 1, rows()});
  return true;
}

size_t KeyedBlocks::rows() const {
  return blocks.empty() ? 0 : blocks.back().first_row + static_cast<size_t>(blocks.back().length);
}

size_t KeyedBlocks::RowOf(int64_t key) const {
  // The last block starting at or before key; keys before every block use the first.
  auto it = std::upper_bound(blocks.begin(), blocks.end(), key,
                             [](int64_t k, const Block& b) { return k < b.first_key; });
  const Block& b = it == blocks.begin() ? blocks.front() : *std::prev(it);
  int64_t offset = (key - b.first_key) % b.length;
  if (offset < 0) offset += b.length;
  return b.first_row + static_cast<size_t>(offset);
}

int KindCurves::KindIndex(const std::string& kind) const {
  const auto it = std::find(kinds.begin(), kinds.end(), kind);
  return it == kinds.end() ? -1 : static_cast<int>(it - kinds.begin());
}

bool TouScheduleMatches(const TouSchedule& s, unsigned month, unsigned day, bool weekend) {
  if (s.days == DayMask::kWeekdays && weekend) return false;
  if (s.days == DayMask::kWeekends && !weekend) return false;
  const unsigned md = month * 100 + day;
  const unsigned from = static_cast<unsigned>(s.start_month * 100 + s.start_day);
  const unsigned to = static_cast<unsigned>(s.end_month * 100 + s.end_day);
  return from <= to ? (md >= from && md <= to) : (md >= from || md <= to);  // wraps New Year
}

}  // namespace pevsched
