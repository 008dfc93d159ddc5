#include "gap/log_collector.hpp"

#include <algorithm>
#include <memory>

#include "protocol/codec.hpp"
#include "protocol/message_limits.hpp"
#include "transport/event_log.hpp"

namespace pevsched {
namespace {

// Keeps the message if it decodes; returns whether the fingerprint was T's at all.
template <class T>
bool Take(const LogRecord& r, int64_t fingerprint, CollectedLog* log, std::optional<T>* out) {
  if (fingerprint != T::getHash()) return false;
  T msg;
  if (Decode(r.data.data(), r.data.size(), &msg)) {
    *out = std::move(msg);
  } else {
    ++log->undecodable;
  }
  return true;
}

template <class T>
void Reject(std::optional<T>* m, const GapLimits& l, CollectedLog* log) {
  if (*m && !WithinLimits(**m, l)) {
    m->reset();
    ++log->rejected;
  }
}

// The second pass's view of a record: the gradient, if it is one the first pass counted as good.
std::optional<pev::gradient_t> GoodGradient(const LogRecord& r, const GapLimits& limits) {
  int64_t fp = 0;
  if (r.oversized || !ReadFingerprint(r.data.data(), r.data.size(), &fp) || fp != pev::gradient_t::getHash())
    return std::nullopt;
  pev::gradient_t g;
  if (!Decode(r.data.data(), r.data.size(), &g) || !WithinLimits(g, limits)) return std::nullopt;
  return g;
}

void Store(const LogRecord& r, const GapLimits& limits, CollectedLog* log) {
  int64_t fp = 0;
  if (r.oversized) {
    ++log->oversized;
    return;
  }
  if (!ReadFingerprint(r.data.data(), r.data.size(), &fp)) {
    ++log->foreign;
    return;
  }
  std::optional<pev::gradient_t> g;
  std::optional<pev::horizon_t> h;
  std::optional<pev::agent_problem_t> p;
  std::optional<pev::benchmark_t> b;
  std::optional<pev::plan_t> plan;
  std::optional<pev::allocation_t> a;
  if (!Take(r, fp, log, &g) && !Take(r, fp, log, &h) && !Take(r, fp, log, &p) &&
      !Take(r, fp, log, &b) && !Take(r, fp, log, &plan) && !Take(r, fp, log, &a)) {
    ++log->foreign;  // flux_t and anything else: not needed for the gap
    return;
  }
  Reject(&g, limits, log);
  Reject(&h, limits, log);
  Reject(&p, limits, log);
  Reject(&b, limits, log);
  Reject(&plan, limits, log);
  Reject(&a, limits, log);
  auto slot = [&](const pev::header_t& hd) -> HorizonLog& {
    HorizonLog& hl = log->horizons[hd.horizon_id];
    hl.horizon_id = hd.horizon_id;
    return hl;
  };
  if (g) {
    HorizonLog& hl = slot(g->header);
    const int sender = g->header.sender_id, k = g->header.iteration;
    hl.max_gradient_sender = std::max(hl.max_gradient_sender, sender);
    if (g->finished != pev::gradient_t::GOING_ON) {
      const auto it = hl.finish_decisions.find(sender);
      if (it == hl.finish_decisions.end() || k < it->second.iteration)
        hl.finish_decisions[sender] = FinishDecision{k, g->finished, g->criterion};
    }
  } else if (h) {
    HorizonLog& hl = slot(h->header);
    if (!hl.announcement || h->start != 0) hl.announcement = std::move(*h);
  } else if (p) {
    slot(p->header).problems[p->header.sender_id] = std::move(*p);
  } else if (b) {
    slot(b->header).benchmark = std::move(*b);
  } else if (plan) {
    HorizonLog& hl = slot(plan->header);
    // A PENDING plan never replaces a decided one: the grid republishes the decision.
    if (!hl.plan || plan->committed != pev::plan_t::PENDING) hl.plan = std::move(*plan);
  } else if (a) {
    slot(a->header).allocations[a->header.sender_id] = std::move(*a);
  }
}

// Both passes read the same way (resync past damage), so they see the same records.
std::unique_ptr<LogReader> OpenLog(const std::string& path, std::string* error) {
  LogReaderOptions options;
  options.resync = true;
  auto reader = std::make_unique<LogReader>(path, options);
  if (!reader->good()) {
    *error = reader->error().empty() ? "cannot open " + path : reader->error();
    return nullptr;
  }
  return reader;
}

}  // namespace

bool CollectLog(const std::string& path, CollectedLog* out, std::string* error, const GapLimits& limits) {
  const auto opened = OpenLog(path, error);
  if (!opened) return false;
  LogReader& reader = *opened;
  LogRecord r;
  while (reader.Next(&r)) Store(r, limits, out);
  out->events = reader.events_read();
  out->damaged = reader.damaged();
  out->damage = reader.error();
  out->damage_count = reader.damage_count();
  out->skipped_bytes = reader.skipped_bytes();
  out->file_bytes = reader.file_size();
  return true;
}

bool StreamGradients(const std::string& path, const GapLimits& limits, GradientSink* sink, std::string* error) {
  const auto reader = OpenLog(path, error);
  if (!reader) return false;
  LogRecord r;
  while (reader->Next(&r)) {
    std::optional<pev::gradient_t> g = GoodGradient(r, limits);
    if (!g) continue;
    sink->Gradient(g->header.horizon_id, g->header.iteration, g->header.sender_id,
                   GradientSample{std::move(g->x), std::move(g->z), g->f, g->finished, std::move(g->criterion)});
  }
  return true;
}

}  // namespace pevsched
