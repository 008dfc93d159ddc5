// Charging profiles from committed plans (docs/ocpp.md "Profiles"): a station's committed x
// over the rest of the horizon becomes one Absolute TxProfile in the charger's unit, each limit
// rounded down to 0.1 (pitfall 4), at most max_periods periods (pitfall 10), stack level from
// config (pitfall 2), startSchedule at the slot boundary in UTC (pitfall 6). No I/O.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include <nlohmann/json.hpp>

#include "charger/charger_config.hpp"
#include "ocpp/charging_limit.hpp"
#include "ocpp/version.hpp"

namespace pevsched::charger {

// The one rule of what a charger takes of a limit (ocpp/charging_limit.hpp), for this charger.
using ocpp::RoundDownTenth;
inline double LimitInUnit(double kw, const OcppConfig& config) { return ocpp::LimitInUnit(kw, config.Resolution()); }
inline double LimitToKw(double limit, const OcppConfig& config) { return ocpp::LimitToKw(limit, config.Resolution()); }

struct TxPlan {
  int profile_id = 0;          // one per transaction, stable across commits
  std::string transaction_id;  // 1.6: the integer as text
  int connector = 1;           // 1.6 connectorId, 2.0.1 evseId
  int64_t start_utc = 0;       // the slot boundary where x[0] applies
  int slot_seconds = 900;
  std::vector<double> x_kw;    // committed power from start_utc, one per slot
  int64_t valid_to_utc = 0;    // the declared departure (0: none)
};

struct SchedulePeriod {
  int start_s = 0;
  double limit = 0;
  bool operator==(const SchedulePeriod&) const = default;
};

// The periods of `plan`: equal neighbouring limits merged, the first at 0, then cut to
// config.max_periods; `duration_s` is what they cover (after the cut the charger falls back to
// its TxDefaultProfile rather than holding the last limit for ever).
std::vector<SchedulePeriod> Periods(const TxPlan& plan, const OcppConfig& config, int* duration_s);

// The SetChargingProfile request payload for `plan` in `version`.
nlohmann::json TxProfileRequest(const TxPlan& plan, const OcppConfig& config, ocpp::Version version);
// The boot-time guard (pitfall 9): TxDefaultProfile on connector/EVSE 0, stack level 0,
// Relative, one period at config.safe_share_kw.
nlohmann::json DefaultProfileRequest(const OcppConfig& config, ocpp::Version version);
// GetCompositeSchedule for `connector` over `duration_s` in the charger's unit.
nlohmann::json CompositeScheduleRequest(int connector, int duration_s, const OcppConfig& config,
                                        ocpp::Version version);

// A limit read back in kW, and one step of the unit it was written in (0.1 W or 0.1 A).
struct LimitKw {
  double kw = 0;
  double step_kw = 0;
};
// The limit in force at now_utc of one of our SetChargingProfile requests (an Absolute TxProfile).
std::optional<LimitKw> ProfileLimitKw(const nlohmann::json& request, ocpp::Version version, int64_t now_utc,
                                      double voltage_v);
// The first period of a GetCompositeSchedule answer (what the charger will allow now), read in
// the answer's own unit and numberPhases, 3 when left out (pitfall 3); nullopt when it has none.
std::optional<LimitKw> CompositeLimitKw(const nlohmann::json& answer, ocpp::Version version, double voltage_v);

inline constexpr int kDefaultProfileId = 1;  // transactions' profiles are numbered from 100

}  // namespace pevsched::charger
