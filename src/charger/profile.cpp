#include "charger/profile.hpp"

#include <algorithm>
#include <cmath>

#include "charger/utc_time.hpp"

namespace pevsched::charger {

std::vector<SchedulePeriod> Periods(const TxPlan& plan, const OcppConfig& c, int* duration_s) {
  std::vector<SchedulePeriod> out;
  int covered = 0;
  for (size_t s = 0; s < plan.x_kw.size(); ++s) {
    const double limit = LimitInUnit(plan.x_kw[s], c);
    const int start = static_cast<int>(s) * plan.slot_seconds;
    if (out.empty() || out.back().limit != limit) {
      if (static_cast<int>(out.size()) == c.max_periods) break;
      out.push_back({start, limit});
    }
    covered = start + plan.slot_seconds;
  }
  *duration_s = covered;
  return out;
}

nlohmann::json TxProfileRequest(const TxPlan& plan, const OcppConfig& c, ocpp::Version version) {
  int duration = 0;
  nlohmann::json periods = nlohmann::json::array();
  for (const SchedulePeriod& p : Periods(plan, c, &duration))
    periods.push_back({{"startPeriod", p.start_s}, {"limit", p.limit}, {"numberPhases", c.phases}});
  nlohmann::json schedule = {{"startSchedule", FormatUtc(plan.start_utc)}, {"duration", duration},
                             {"chargingRateUnit", ToString(c.rate_unit)}, {"chargingSchedulePeriod", periods}};
  nlohmann::json profile = {{"stackLevel", c.stack_level}, {"chargingProfilePurpose", "TxProfile"},
                            {"chargingProfileKind", "Absolute"}};
  if (plan.valid_to_utc > 0) profile["validTo"] = FormatUtc(plan.valid_to_utc);
  if (version == ocpp::Version::kOcpp16) {
    profile["chargingProfileId"] = plan.profile_id;
    profile["transactionId"] = std::stoll(plan.transaction_id);
    profile["chargingSchedule"] = schedule;
    return {{"connectorId", plan.connector}, {"csChargingProfiles", profile}};
  }
  profile["id"] = plan.profile_id;
  profile["transactionId"] = plan.transaction_id;
  schedule["id"] = plan.profile_id;
  profile["chargingSchedule"] = nlohmann::json::array({schedule});
  return {{"evseId", plan.connector}, {"chargingProfile", profile}};
}

nlohmann::json DefaultProfileRequest(const OcppConfig& c, ocpp::Version version) {
  nlohmann::json schedule = {
      {"chargingRateUnit", ToString(c.rate_unit)},
      {"chargingSchedulePeriod",
       {{{"startPeriod", 0}, {"limit", LimitInUnit(c.safe_share_kw, c)}, {"numberPhases", c.phases}}}}};
  nlohmann::json profile = {{"stackLevel", 0}, {"chargingProfilePurpose", "TxDefaultProfile"},
                            {"chargingProfileKind", "Relative"}};
  if (version == ocpp::Version::kOcpp16) {
    profile["chargingProfileId"] = kDefaultProfileId;
    profile["chargingSchedule"] = schedule;
    return {{"connectorId", 0}, {"csChargingProfiles", profile}};
  }
  profile["id"] = kDefaultProfileId;
  schedule["id"] = kDefaultProfileId;
  profile["chargingSchedule"] = nlohmann::json::array({schedule});
  return {{"evseId", 0}, {"chargingProfile", profile}};
}

nlohmann::json CompositeScheduleRequest(int connector, int duration_s, const OcppConfig& c, ocpp::Version version) {
  nlohmann::json r = {{"duration", duration_s}, {"chargingRateUnit", ToString(c.rate_unit)}};
  r[version == ocpp::Version::kOcpp16 ? "connectorId" : "evseId"] = connector;
  return r;
}

namespace {

// The period of schedule `s` in force `elapsed_s` after its start (the first before it), in
// kW, read in the schedule's own unit and numberPhases (3 when left out, as both versions
// say): pitfall 3. Whatever a charger sent, a malformed schedule is nullopt, never a throw.
std::optional<LimitKw> ScheduleLimitKw(const nlohmann::json& s, double voltage_v, int64_t elapsed_s) {
  if (!s.is_object() || !s.contains("chargingRateUnit") || !s.contains("chargingSchedulePeriod")) return std::nullopt;
  const nlohmann::json& unit = s["chargingRateUnit"];
  const nlohmann::json& periods = s["chargingSchedulePeriod"];
  if (!unit.is_string() || (unit != "W" && unit != "A") || !periods.is_array() || periods.empty()) return std::nullopt;
  const nlohmann::json* in_force = &periods[0];
  for (const nlohmann::json& p : periods)
    if (p.is_object() && p.contains("startPeriod") && p["startPeriod"].is_number() &&
        p["startPeriod"].get<double>() <= static_cast<double>(elapsed_s))
      in_force = &p;
  if (!in_force->is_object() || !in_force->contains("limit") || !(*in_force)["limit"].is_number()) return std::nullopt;
  const double limit = (*in_force)["limit"].get<double>();
  if (unit == "W") return LimitKw{limit / 1000.0, 0.1 / 1000.0};
  const nlohmann::json phases = in_force->value("numberPhases", nlohmann::json(3));
  if (!phases.is_number_integer() || phases.get<int>() < 1 || phases.get<int>() > 3) return std::nullopt;
  const double kw_per_amp = voltage_v * phases.get<int>() / 1000.0;
  return LimitKw{limit * kw_per_amp, 0.1 * kw_per_amp};
}

}  // namespace

std::optional<LimitKw> ProfileLimitKw(const nlohmann::json& request, ocpp::Version version, int64_t now_utc,
                                      double voltage_v) {
  const bool v16 = version == ocpp::Version::kOcpp16;
  const nlohmann::json& profile = request.at(v16 ? "csChargingProfiles" : "chargingProfile");
  const nlohmann::json& s = v16 ? profile.at("chargingSchedule") : profile.at("chargingSchedule").at(0);
  const std::optional<int64_t> start = ParseUtc(s.at("startSchedule").get<std::string>());
  return ScheduleLimitKw(s, voltage_v, start ? now_utc - *start : 0);
}

std::optional<LimitKw> CompositeLimitKw(const nlohmann::json& answer, ocpp::Version version, double voltage_v) {
  const char* key = version == ocpp::Version::kOcpp16 ? "chargingSchedule" : "schedule";
  if (!answer.is_object() || !answer.contains(key)) return std::nullopt;
  return ScheduleLimitKw(answer[key], voltage_v, 0);  // a composite starts now
}

}  // namespace pevsched::charger
