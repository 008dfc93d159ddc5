#pragma once
// Lean messages carry an agent's values on its active slots only. Gather packs a full row into
// them, Scatter unpacks into a full row (the other slots keep what the row held).
#include <cstddef>
#include <vector>

namespace pevsched {

template <class Mask>
std::vector<int> ActiveSlotList(const Mask* mask, int slots) {
  std::vector<int> list;
  for (int t = 0; t < slots; ++t)
    if (mask == nullptr || mask[t]) list.push_back(t);
  return list;
}

inline std::vector<double> Gather(const double* full, const std::vector<int>& slots) {
  std::vector<double> out(slots.size());
  for (size_t c = 0; c < slots.size(); ++c) out[c] = full[slots[c]];
  return out;
}

// False (and `full` untouched) if the sizes disagree.
inline bool Scatter(const std::vector<double>& compact, const std::vector<int>& slots, std::vector<double>* full) {
  if (compact.size() != slots.size()) return false;
  for (size_t c = 0; c < slots.size(); ++c) (*full)[static_cast<size_t>(slots[c])] = compact[c];
  return true;
}

}  // namespace pevsched
