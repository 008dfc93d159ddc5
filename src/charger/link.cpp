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
          {"ignored_profiles", ignored_profiles}};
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
  Queue("SetChargingProfile", DefaultProfileRequest(config_, version_));
  for (const auto& [id, t] : state_->transactions) QueueProfile(t);
}

void ChargePointLink::OnCommit(const Commit& commit) {
  commit_ = commit;
  for (const auto& [id, t] : state_->transactions) QueueProfile(t);
}

// Pitfall 7: a charger may accept a profile and ignore it; only the meter tells. The mean power
// between two readings is compared with the highest limit in force over that interval, plus
// the meter's resolution; two such intervals in a row mark the charger uncontrolled (one could
// be a limit change the charger applied a little late). docs/ocpp.md "Ignored profiles".
void ChargePointLink::CheckObeys(Transaction* t, double previous_wh, int64_t previous_utc) {
  const int64_t dt = t->register_utc - previous_utc;
  if (!commit_ || previous_wh < 0 || dt < 1 || previous_utc < commit_->start_utc) return;
  const auto first = static_cast<size_t>((previous_utc - commit_->start_utc) / commit_->slot_seconds);
  const auto last = static_cast<size_t>((t->register_utc - 1 - commit_->start_utc) / commit_->slot_seconds);
  if (last >= commit_->x_kw.size()) return;
  double limit_kw = 0;
  for (size_t s = first; s <= last; ++s)
    limit_kw = std::max(limit_kw, LimitToKw(LimitInUnit(commit_->x_kw[s], config_), config_));
  const double power_kw = (t->register_wh - previous_wh) / 1000.0 * 3600.0 / static_cast<double>(dt);
  const double resolution_kw = 1.0 / 1000.0 * 3600.0 / static_cast<double>(dt);  // one Wh over dt
  const bool over = power_kw > limit_kw * 1.05 + 0.1 + resolution_kw;
  t->over_limit_samples = over ? t->over_limit_samples + 1 : 0;
  if (t->over_limit_samples >= 2 && !t->uncontrolled) {
    t->uncontrolled = true;
    ++counters_->ignored_profiles;
  }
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
