// One charge point's OCPP-J conversation, without the network: frames in, frames out. The
// WebSocket server (ws_server.hpp) feeds it text frames and sends what it returns; tests drive
// it directly. One outstanding CALL per direction (OCPP-J §4.1.1): ours wait in a queue.
// docs/ocpp.md "pev-charger".
#pragma once

#include <cstdint>
#include <deque>
#include <functional>
#include <map>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

#include <nlohmann/json.hpp>

#include "charger/charger_config.hpp"
#include "charger/charger_state.hpp"
#include "charger/commit_file.hpp"
#include "ocpp/frame.hpp"

namespace pevsched::charger {

struct LinkCounters {
  int64_t frames_in = 0, calls_in = 0, calls_answered = 0;
  std::map<std::string, int64_t> errors_sent;  // CALLERRORs we answered with, by wire code
  int64_t unanswered_bad_frames = 0;           // malformed frames the spec says not to answer
  int64_t calls_out = 0, retries = 0, rejected = 0, errors_received = 0, stray_results = 0;
  int64_t profiles_accepted = 0, composites_confirmed = 0, composite_mismatches = 0, ignored_profiles = 0;
  int64_t meter_interval_set = 0;  // the charger accepted ocpp.meter_interval_s
  int64_t verified_by_meter = 0;   // the charger held a zero limit (ChargerState::verified set)
  nlohmann::json ToJson() const;
};

class ChargePointLink {
 public:
  using Persist = std::function<void(const ChargerState&)>;
  using Clock = std::function<int64_t()>;
  // `counters` outlive the link: the endpoint keeps one set over every connection.
  ChargePointLink(ocpp::Version version, const OcppConfig& config, ChargerState* state, LinkCounters* counters,
                  Persist persist, Clock now);

  // A text frame from the charger: the frames to send back (the answer, if any).
  std::vector<std::string> OnFrame(std::string_view text);
  // The connection is up (again): the boot guard and every open transaction's profile are
  // queued anew (a charger may have lost them; pitfall 7).
  void OnConnected();
  // A new commit: every open transaction with a known id gets its TxProfile.
  void OnCommit(const Commit& commit);
  // Our next CALL when none is outstanding (it then is), else nullopt.
  std::optional<std::string> NextCall();
  // The outstanding CALL again, same uniqueId, after a time-out (pitfall 13); nullopt if none.
  std::optional<std::string> RetryCall();
  bool CallOutstanding() const { return outstanding_.has_value(); }

  const LinkCounters& counters() const { return *counters_; }
  ocpp::Version version() const { return version_; }

 private:
  struct OutCall {
    ocpp::Call call;
    std::string transaction_id;  // for SetChargingProfile / GetCompositeSchedule
    double expect_kw = -1;       // GetCompositeSchedule: the TxProfile's limit in force (< 0: none)
  };
  using Handler = nlohmann::json (ChargePointLink::*)(const nlohmann::json&);

  std::optional<std::string> Answer(const ocpp::Call& call);
  void OnResult(const std::string& id, const nlohmann::json* payload);
  void Queue(std::string action, nlohmann::json payload, std::string transaction_id = "");
  void QueueProfile(const Transaction& t);
  void CheckComposite(const OutCall& done, const nlohmann::json& answer);
  void Save() { persist_(*state_); }
  Transaction& Start(const std::string& id, int connector, int64_t at, double meter_start_wh);
  void Reading(Transaction* t, const nlohmann::json& meter_values);
  void CheckObeys(Transaction* t, double previous_wh, int64_t previous_utc);
  static bool HeldAZeroLimit(const Transaction& t, double newest_limit_kw, double power_kw, double resolution_kw);
  struct Limits {
    double newest = 0;  // the newest commit's highest limit over the interval (kW)
    double any = 0;     // also every limit that may still have been in force (a late profile)
  };
  std::optional<Limits> LimitsKw(int64_t from_utc, int64_t to_utc) const;

  // handlers (handlers.cpp)
  nlohmann::json BootNotification(const nlohmann::json& p);
  nlohmann::json Heartbeat(const nlohmann::json& p);
  nlohmann::json StatusNotification(const nlohmann::json& p);
  nlohmann::json Authorize(const nlohmann::json& p);
  nlohmann::json StartTransaction(const nlohmann::json& p);
  nlohmann::json StopTransaction(const nlohmann::json& p);
  nlohmann::json TransactionEvent(const nlohmann::json& p);
  nlohmann::json MeterValues(const nlohmann::json& p);
  nlohmann::json NotifyEVChargingNeeds(const nlohmann::json& p);
  static const std::map<std::string, Handler>& Handlers();

  ocpp::Version version_;
  const OcppConfig& config_;
  ChargerState* state_;
  LinkCounters* counters_;
  Persist persist_;
  Clock now_;
  std::deque<OutCall> queue_;
  std::optional<OutCall> outstanding_;
  std::optional<Commit> commit_;
  std::optional<Commit> previous_commit_;  // in force until commit_'s profile reached the charger
  int64_t next_call_id_ = 1;
};

// A payload that breaks its schema: answered with `code` (handlers throw it).
struct PayloadError {
  ocpp::ErrorCode code;
  std::string description;
};

// The x of `commit` as a TxPlan for transaction `t`.
struct TxPlan;
TxPlan PlanFor(const Commit& commit, const Transaction& t);

}  // namespace pevsched::charger
