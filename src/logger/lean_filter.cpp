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

void LeanFilter::Release(std::vector<Item>* out) {
  while (!held_.empty()) {
    Held& front = held_.front();
    bool keep = true;
    if (front.iteration) {
      const auto& [run, k] = *front.iteration;
      // A negative iteration is no fleet's; it is kept, so nothing odd is lost silently.
      const bool sampled = k < 0 || k % options_.every == 0;
      const bool settled = static_cast<int64_t>(latest_.at(run)) - k >= options_.tail;
      if (!sampled && !settled) {
        if (held_bytes_ <= options_.max_held_bytes) return;  // may still be among the last
        ++forced_;
      }
      keep = sampled || !settled;
    }
    held_bytes_ -= static_cast<int64_t>(front.item.data.size());
    if (keep) {
      out->push_back(std::move(front.item));
    } else {
      ++dropped_;
    }
    held_.pop_front();
  }
}

void LeanFilter::Finish(std::vector<Item>* out) {
  for (Held& h : held_) out->push_back(std::move(h.item));
  held_.clear();
  held_bytes_ = 0;
}

}  // namespace pevsched::logger
