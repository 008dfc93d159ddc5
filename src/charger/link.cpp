#include "charger/link.hpp"

#include <algorithm>
#include <cmath>
#include <iostream>

#include <fmt/format.h>

#include "charger/profile.hpp"

namespace pevsched::charger {

nlohmann::json LinkCounters::ToJson() const {
  return {{"frames_in", frames_in}, {"calls_in", calls_in}, {"calls_answered", calls_answered},
          {"errors_sent", errors_sent}, {"unanswered_bad_frames", unanswered_bad_frames}, {"calls_out", calls_out},
          {"retries", retries}, {"rejected", rejected}, {"errors_received", errors_received},
          {"stray_results", stray_results}, {"profiles_accepted", profiles_accepted},
          {"composites_confirmed", composites_confirmed}, {"composite_mismatches", composite_mismatches},
          {"ignored_profiles", ignored_profiles}, {"verified_by_meter", verified_by_meter}, {"meter_interval_set", meter_interval_set}};
}

TxPlan PlanFor(const Commit& commit, const Transaction& t) {
  TxPlan plan;
  plan.profile_id = t.profile_id;
  plan.transaction_id = t.id;
  plan.connector = t.connector;
  plan.start_utc = commit.start_utc;
  plan.slot_seconds = commit.slot_seconds;
  plan.x_kw = commit.x_kw;
  plan.valid_to_utc = t.departure_utc;
  return plan;
}

ChargePointLink::ChargePointLink(ocpp::Version version, const OcppConfig& config, ChargerState* state,
                                 LinkCounters* counters, Persist persist, Clock now)
    : version_(version), config_(config), state_(state), counters_(counters), persist_(std::move(persist)),
      now_(std::move(now)) {}

std::vector<std::string> ChargePointLink::OnFrame(std::string_view text) {
  ++counters_->frames_in;
  ocpp::ParseOptions options;
  options.version = version_;
  options.max_frame_bytes = static_cast<std::size_t>(config_.max_frame_bytes);
  const ocpp::ParseResult parsed = ocpp::ParseFrame(text, options);
  std::vector<std::string> out;
  if (const auto* failure = std::get_if<ocpp::ParseFailure>(&parsed)) {
    if (failure->reply) {
      ++counters_->errors_sent[std::string(*ocpp::ToString(failure->reply->code, version_))];
      out.push_back(ocpp::Serialise(*failure->reply, version_));
    } else {
      ++counters_->unanswered_bad_frames;
    }
    // A broken answer to our CALL still ends it: the charger will not send a second one.
    if (failure->id && outstanding_ && outstanding_->call.id == *failure->id) OnResult(*failure->id, nullptr);
  } else if (const auto* call = std::get_if<ocpp::Call>(&parsed)) {
    if (auto answer = Answer(*call)) out.push_back(std::move(*answer));
  } else if (const auto* result = std::get_if<ocpp::CallResult>(&parsed)) {
    OnResult(result->id, &result->payload);
  } else if (const auto* error = std::get_if<ocpp::CallError>(&parsed)) {
    ++counters_->errors_received;
    OnResult(error->id, nullptr);
  }
  return out;
}

std::optional<std::string> ChargePointLink::Answer(const ocpp::Call& call) {
  ++counters_->calls_in;
  const auto& handlers = Handlers();
  const auto it = handlers.find(call.action);
  ocpp::CallError error{call.id, ocpp::ErrorCode::kNotSupported,
                        fmt::format("{} is not supported by this central system", call.action), nlohmann::json::object()};
  if (it != handlers.end()) {
    try {
      const nlohmann::json payload = call.payload.is_null() ? nlohmann::json::object() : call.payload;
      const nlohmann::json answer = (this->*(it->second))(payload);
      ++counters_->calls_answered;
      return ocpp::Serialise(ocpp::CallResult{call.id, answer});
    } catch (const PayloadError& e) {
      error.code = e.code;
      error.description = e.description;
    } catch (const nlohmann::json::exception& e) {
      error.code = ocpp::ErrorCode::kTypeConstraintViolation;
      error.description = e.what();
    }
  }
  ++counters_->errors_sent[std::string(*ocpp::ToString(error.code, version_))];
  return ocpp::Serialise(error, version_);
}

void ChargePointLink::OnResult(const std::string& id, const nlohmann::json* payload) {
  if (!outstanding_ || outstanding_->call.id != id) {
    ++counters_->stray_results;
    return;
  }
  const OutCall done = std::move(*outstanding_);
  outstanding_.reset();
  if (!payload) return;  // a CALLERROR is an answer: never retried (pitfall 13)
  const std::string status = payload->is_object() ? payload->value("status", "") : "";
  if (done.call.action == "SetChargingProfile") {
    if (status != "Accepted") {
      ++counters_->rejected;  // Rejected: not retried; the next commit tries again
      return;
    }
    if (done.transaction_id.empty()) return;  // the boot guard
    ++counters_->profiles_accepted;
    const auto t = state_->transactions.find(done.transaction_id);
    if (t == state_->transactions.end() || !commit_) return;
    Queue("GetCompositeSchedule",
          CompositeScheduleRequest(t->second.connector, config_.slot_minutes * 60, config_, version_), t->first);
    const std::optional<LimitKw> in_force = ProfileLimitKw(done.call.payload, version_, now_(), config_.voltage_v);
    queue_.back().expect_kw = in_force ? in_force->kw : -1;
  } else if (done.call.action == "GetCompositeSchedule" && status == "Accepted") {
    CheckComposite(done, *payload);
  } else if (done.call.action == "ChangeConfiguration" || done.call.action == "SetVariables") {
    const nlohmann::json* results =
        payload->is_object() && payload->contains("setVariableResult") ? &payload->at("setVariableResult") : nullptr;
    const bool accepted = done.call.action == "ChangeConfiguration"
                              ? status == "Accepted"
                              : results && results->is_array() && results->size() == 1 && (*results)[0].is_object() &&
                                    (*results)[0].value("attributeStatus", "") == "Accepted";
    ++(accepted ? counters_->meter_interval_set : counters_->rejected);  // never retried
  }
}

// Pitfall 3: the answer read in its own unit and phases must say what the profile says.
void ChargePointLink::CheckComposite(const OutCall& done, const nlohmann::json& answer) {
  const std::optional<LimitKw> got = CompositeLimitKw(answer, version_, config_.voltage_v);
  if (done.expect_kw < 0 || (got && std::fabs(got->kw - done.expect_kw) <= got->step_kw + 1e-9)) {
    ++counters_->composites_confirmed;
    return;
  }
  ++counters_->composite_mismatches;
  std::cerr << fmt::format("pev-charger: transaction {}: the composite schedule allows {} kW, the profile {} kW\n",
                           done.transaction_id, got ? fmt::format("{:.4f}", got->kw) : std::string("no"),
                           done.expect_kw);
}

void ChargePointLink::Queue(std::string action, nlohmann::json payload, std::string transaction_id) {
  // Queued twice (a commit while the last one's profile waits): only the newest counts.
  if (action == "SetChargingProfile")
    std::erase_if(queue_, [&](const OutCall& c) { return c.call.action == action && c.transaction_id == transaction_id; });
  queue_.push_back({ocpp::Call{fmt::format("cs-{}", next_call_id_++), std::move(action), std::move(payload)},
                    std::move(transaction_id)});
}

void ChargePointLink::QueueProfile(const Transaction& t) {
  if (!commit_ || !t.Open() || t.id.empty()) return;  // never before the transaction id (pitfall 1)
  Queue("SetChargingProfile", TxProfileRequest(PlanFor(*commit_, t), config_, version_), t.id);
}

void ChargePointLink::OnConnected() {
  queue_.clear();
  outstanding_.reset();
  // The meter's sample interval first: the ignored-profile detector is as fast as it (pitfall 7).
  if (config_.meter_interval_s > 0) {
    const std::string seconds = std::to_string(config_.meter_interval_s);
    if (version_ == ocpp::Version::kOcpp16)
      Queue("ChangeConfiguration", {{"key", "MeterValueSampleInterval"}, {"value", seconds}});
    else
      Queue("SetVariables", {{"setVariableData", {{{"attributeValue", seconds},
                                                   {"component", {{"name", "SampledDataCtrlr"}}},
                                                   {"variable", {{"name", "TxUpdatedInterval"}}}}}}});
  }
  Queue("SetChargingProfile", DefaultProfileRequest(config_, version_));
  for (const auto& [id, t] : state_->transactions) QueueProfile(t);
}

void ChargePointLink::OnCommit(const Commit& commit) {
  if (commit_ && commit_->start_utc != commit.start_utc) previous_commit_ = commit_;
  commit_ = commit;
  for (const auto& [id, t] : state_->transactions) QueueProfile(t);
}

namespace {

// The highest limit, in kW as the charger takes it, of `c` over the slots of [from, to) it
// covers; nullopt when it covers none of them or the interval runs past its end.
std::optional<double> CommitLimitKw(const Commit& c, int64_t from, int64_t to, const OcppConfig& config) {
  from = std::max(from, c.start_utc);
  if (to <= from) return std::nullopt;
  const auto first = static_cast<size_t>((from - c.start_utc) / c.slot_seconds);
  const auto last = static_cast<size_t>((to - 1 - c.start_utc) / c.slot_seconds);
  if (last >= c.x_kw.size()) return std::nullopt;
  double limit_kw = 0;
  for (size_t s = first; s <= last; ++s) limit_kw = std::max(limit_kw, LimitToKw(LimitInUnit(c.x_kw[s], config), config));
  return limit_kw;
}

}  // namespace

// The most the charger may have drawn over [from, to): `newest`, the newest commit's limits;
// `any`, also the previous commit's and the boot guard's over the newest commit's first slot,
// where its profile may have reached the charger late (the negotiation runs after the
// boundary). nullopt: no commit covers the whole interval.
std::optional<ChargePointLink::Limits> ChargePointLink::LimitsKw(int64_t from, int64_t to) const {
  if (!commit_) return std::nullopt;
  const int64_t start = commit_->start_utc;
  const std::optional<double> newest = CommitLimitKw(*commit_, from, to, config_);
  if (!newest && to > start) return std::nullopt;  // past the newest commit's end
  const int64_t late_until = std::min(to, start + commit_->slot_seconds);
  if (from >= late_until) return Limits{*newest, *newest};
  // Until the newest profile arrives: the previous one, or the boot guard (a transaction newer
  // than the previous commit had only its TxDefaultProfile).
  const double guard_kw = LimitToKw(LimitInUnit(config_.safe_share_kw, config_), config_);
  if (!previous_commit_) {
    if (from < start) return std::nullopt;
    return Limits{*newest, std::max(*newest, guard_kw)};
  }
  const std::optional<double> before = CommitLimitKw(*previous_commit_, from, late_until, config_);
  if (!before) return std::nullopt;
  const double any = std::max({newest.value_or(0.0), *before, guard_kw});
  return Limits{newest.value_or(any), any};
}

// Pitfall 7: a charger may accept a profile and ignore it; only the meter tells. The mean power
// between two readings is compared with the limits in force over that interval, plus 5 %,
// 0.1 kW and the meter's resolution. Over every limit that may have been in force (the
// previous commit's too, where the newest may have arrived late): a clear excess, marked
// uncontrolled at that first reading, as soon as the meter (MeterValueSampleInterval) can
// tell. Over only the newest limit: marked at the second such interval in a row (the first
// could be the new limit applied late). Once per transaction. docs/ocpp.md "Ignored profiles".
void ChargePointLink::CheckObeys(Transaction* t, double previous_wh, int64_t previous_utc) {
  const int64_t dt = t->register_utc - previous_utc;
  if (previous_wh < 0 || dt < 1) return;
  const std::optional<Limits> limits = LimitsKw(previous_utc, t->register_utc);
  if (!limits) return;
  const double power_kw = (t->register_wh - previous_wh) / 1000.0 * 3600.0 / static_cast<double>(dt);
  const double resolution_kw = 1.0 / 1000.0 * 3600.0 / static_cast<double>(dt);  // one Wh over dt
  const auto over = [&](double limit_kw) { return power_kw > limit_kw * 1.05 + 0.1 + resolution_kw; };
  t->over_limit_samples = over(limits->newest) ? t->over_limit_samples + 1 : 0;
  if ((over(limits->any) || t->over_limit_samples >= 2) && !t->uncontrolled) {
    t->uncontrolled = true;
    ++counters_->ignored_profiles;
  }
  if (t->uncontrolled) state_->verified = false;
  else if (HeldAZeroLimit(*t, limits->newest, power_kw, resolution_kw) && !state_->verified) {
    state_->verified = true;
    ++counters_->verified_by_meter;
  }
}

// Trust after verification: the one test a meter can make that a charger obeys. Under a zero
// limit (the plan of a reserved charger) an EV still asking for energy draws nothing only if
// the charger holds it back; one that ignores profiles would draw at its full power. The test
// trusts the declared need: an EV that stopped by itself looks the same (docs/ocpp.md).
bool ChargePointLink::HeldAZeroLimit(const Transaction& t, double newest_limit_kw, double power_kw,
                                     double resolution_kw) {
  constexpr double kStillAsksWh = 100.0;
  return newest_limit_kw <= 0.0 && power_kw <= 0.1 + resolution_kw && t.need_wh - t.EnergyWh() >= kStillAsksWh;
}

std::optional<std::string> ChargePointLink::NextCall() {
  if (outstanding_ || queue_.empty()) return std::nullopt;
  outstanding_ = std::move(queue_.front());
  queue_.pop_front();
  ++counters_->calls_out;
  return ocpp::Serialise(outstanding_->call);
}

std::optional<std::string> ChargePointLink::RetryCall() {
  if (!outstanding_) return std::nullopt;
  ++counters_->retries;
  return ocpp::Serialise(outstanding_->call);
}

}  // namespace pevsched::charger
