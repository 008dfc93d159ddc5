#include "logger/lean_filter.hpp"

#include <algorithm>

#include "logger/message_header.hpp"

namespace pevsched::logger {

void LeanFilter::Offer(Item item, std::vector<Item>* out) {
  Held h{std::move(item), std::nullopt};
  const auto& data = h.item.data;
  if (IsPerIterationType(data.data(), data.size())) {
    if (const auto header = PeekHeader(data.data(), data.size())) {
      const Run run{header->fleet_id, header->horizon_id};
      h.iteration = std::make_pair(run, header->iteration);
      auto [it, fresh] = latest_.emplace(run, header->iteration);
      if (!fresh) it->second = std::max(it->second, header->iteration);
    }
  }
  held_bytes_ += static_cast<int64_t>(data.size());
  held_.push_back(std::move(h));
  Release(out);
}

bool LeanFilter::Sampled(const Held& h) const {
  // A negative iteration is no fleet's; it is kept, so nothing odd is lost silently.
  return !h.iteration || h.iteration->second < 0 || h.iteration->second % options_.every == 0;
}

bool LeanFilter::Settled(const Held& h) const {
  const auto& [run, k] = *h.iteration;
  return static_cast<int64_t>(latest_.at(run)) - k >= options_.tail;
}

void LeanFilter::Pop(bool keep, std::vector<Item>* out) {
  Held& front = held_.front();
  held_bytes_ -= static_cast<int64_t>(front.item.data.size());
  if (keep) {
    out->push_back(std::move(front.item));
  } else {
    ++dropped_;
  }
  held_.pop_front();
}

void LeanFilter::Release(std::vector<Item>* out) {
  while (!held_.empty()) {
    const Held& front = held_.front();
    if (Sampled(front)) {
      Pop(true, out);
    } else if (Settled(front)) {
      Pop(false, out);
    } else if (held_bytes_ > options_.max_held_bytes) {
      ++forced_;
      Pop(true, out);
    } else {
      return;  // may still be among the last iterations
    }
  }
}

void LeanFilter::Finish(std::vector<Item>* out) {
  // What is left is the end of each horizon; only what has since fallen out of its horizon's
  // last iterations (held behind a message that had not) is dropped.
  while (!held_.empty()) Pop(Sampled(held_.front()) || !Settled(held_.front()), out);
}

}  // namespace pevsched::logger
