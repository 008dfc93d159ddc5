#include "spy/channel_stats.hpp"

#include <algorithm>
#include <cmath>

#include <fmt/format.h>

#include "spy/spy_types.hpp"
#include "protocol/codec.hpp"

namespace pevsched {
namespace {
// Messages shorter than a fingerprint are filed under this (it is no LCM type's hash).
constexpr int64_t kNoFingerprint = 0;
// Log timestamps are whatever the file says: their difference as int64 can overflow (UB).
double MinusUs(int64_t a, int64_t b) { return static_cast<double>(a) - static_cast<double>(b); }
}  // namespace

ChannelStats::Channel* ChannelStats::Find(const std::string& channel) {
  if (last_ != nullptr && channel == last_name_) return last_;
  last_ = &channels_[channel];  // std::map: pointers stay valid as channels are added
  last_name_ = channel;
  return last_;
}

void ChannelStats::Add(const std::string& channel, int64_t timestamp_us, const void* data,
                       size_t size, int64_t wire_bytes) {
  Channel* c = Find(channel);
  if (messages_ == 0) first_us_ = timestamp_us;
  ++messages_;
  const auto index = static_cast<int64_t>(std::floor(MinusUs(timestamp_us, first_us_) * 1e-6));
  if (c->msgs == 0 || index != c->window.index) {
    c->window = Window{};
    c->window.index = index;
  }
  ++c->window.msgs;
  c->window.bytes += wire_bytes >= 0 ? wire_bytes : static_cast<int64_t>(size);
  if (c->msgs == 0) {
    c->first_us = timestamp_us;
  } else {
    const double dt = MinusUs(timestamp_us, c->last_us);
    const auto n = static_cast<double>(c->msgs);  // number of intervals after this one
    const double delta = dt - c->dt_mean;
    c->dt_mean += delta / n;
    c->dt_m2 += delta * (dt - c->dt_mean);
    // lcm-spy measures the interval from the previous message even across a window's start.
    c->window.min_us = std::min(c->window.min_us, dt);
    c->window.max_us = std::max(c->window.max_us, dt);
    c->window.has_interval = true;
  }
  c->last_us = timestamp_us;
  ++c->msgs;
  c->bytes += wire_bytes >= 0 ? wire_bytes : static_cast<int64_t>(size);

  int64_t hash = kNoFingerprint;
  if (!ReadFingerprint(data, size, &hash)) hash = kNoFingerprint;
  PerHash* h = nullptr;
  for (PerHash& p : c->hashes)
    if (p.hash == hash) h = &p;
  const bool known = !TypeNameForHash(hash, extra_).empty();
  if (h == nullptr) {
    // A log of random fingerprints must not grow this list (a linear scan per message): past
    // kMaxUnknownHashes, unknown ones are only counted, which is all the table needs of them
    // (every message of an unknown type is undecodable; only the row's label needs the list).
    size_t unknown = 0;
    for (const PerHash& p : c->hashes) unknown += TypeNameForHash(p.hash, extra_).empty() ? 1 : 0;
    if (!known && unknown >= kMaxUnknownHashes) {
      ++c->unknown_untracked;
      return;
    }
    h = &c->hashes.emplace_back(PerHash{hash, 0, 0});
  }
  ++h->msgs;
  if (known && wire_bytes < 0 && CheaplyDecodable(hash, data, size, extra_)) ++h->plausible;
}

size_t ChannelStats::tracked_fingerprints(const std::string& channel) const {
  const auto it = channels_.find(channel);
  return it == channels_.end() ? 0 : it->second.hashes.size();
}

std::vector<ChannelRow> ChannelStats::Rows(bool lcm_spy_columns) const {
  std::vector<ChannelRow> rows;
  for (const auto& [name, c] : channels_) {
    ChannelRow r;
    r.channel = name;
    r.msgs = c.msgs;
    // The channel's type is its commonest known fingerprint (else its commonest one), so a
    // few corrupt fingerprints do not relabel a channel; every other message is undecodable.
    const PerHash* best = nullptr;
    for (const PerHash& p : c.hashes) {
      const bool known = !TypeNameForHash(p.hash, extra_).empty();
      const bool best_known = best != nullptr && !TypeNameForHash(best->hash, extra_).empty();
      if (best == nullptr || (known && !best_known) || (known == best_known && p.msgs > best->msgs))
        best = &p;
    }
    if (best != nullptr) {
      const std::string_view type = TypeNameForHash(best->hash, extra_);
      r.type = type.empty() ? UnknownTypeLabel(best->hash) : std::string(type);
      // As lcm-spy: a message of an unknown type is undecodable (it has no class to decode it).
      r.undecodable = c.msgs - (type.empty() ? 0 : best->plausible);
    }
    if (lcm_spy_columns) {
      const Window& w = c.window;  // a window lasts 1 s: counts per window are per second
      r.hz = static_cast<double>(w.msgs);
      r.period_ms = r.hz > 0 ? 1000.0 / r.hz : 0;
      r.jitter_ms = w.has_interval ? (w.max_us - w.min_us) * 1e-3 : 0;
      r.bandwidth_kbs = static_cast<double>(w.bytes) / 1024.0;
      rows.push_back(std::move(r));
      continue;
    }
    const double span_s = MinusUs(c.last_us, c.first_us) * 1e-6;
    if (c.msgs >= 2 && span_s > 0) {
      r.hz = static_cast<double>(c.msgs - 1) / span_s;
      r.period_ms = 1000.0 / r.hz;
      r.bandwidth_kbs = static_cast<double>(c.bytes) / 1024.0 / span_s;
    }
    if (c.msgs >= 2) r.jitter_ms = std::sqrt(c.dt_m2 / static_cast<double>(c.msgs - 1)) * 1e-3;
    rows.push_back(std::move(r));
  }
  return rows;
}

std::string FormatTable(const std::vector<ChannelRow>& rows) {
  size_t wc = 7, wt = 4;
  for (const ChannelRow& r : rows) {
    wc = std::max(wc, r.channel.size());
    wt = std::max(wt, r.type.size());
  }
  std::string out = fmt::format("{:<{}}  {:<{}}  {:>9}  {:>9}  {:>10}  {:>11}  {:>16}  {:>11}\n",
                                "Channel", wc, "Type", wt, "Msgs", "Hz", "1/Hz (ms)",
                                "Jitter (ms)", "Bandwidth (KB/s)", "Undecodable");
  for (const ChannelRow& r : rows)
    out += fmt::format("{:<{}}  {:<{}}  {:>9}  {:>9.2f}  {:>10.3f}  {:>11.3f}  {:>16.2f}  {:>11}\n",
                       r.channel, wc, r.type, wt, r.msgs, r.hz, r.period_ms, r.jitter_ms,
                       r.bandwidth_kbs, r.undecodable);
  return out;
}

nlohmann::json RowsToJson(const std::vector<ChannelRow>& rows) {
  nlohmann::json j = nlohmann::json::array();
  for (const ChannelRow& r : rows)
    j.push_back({{"channel", r.channel},
                 {"type", r.type},
                 {"msgs", r.msgs},
                 {"hz", r.hz},
                 {"period_ms", r.period_ms},
                 {"jitter_ms", r.jitter_ms},
                 {"bandwidth_kbs", r.bandwidth_kbs},
                 {"undecodable", r.undecodable}});
  return j;
}

}  // namespace pevsched
