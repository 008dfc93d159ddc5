#include "openadr/signal_poller.hpp"

#include <filesystem>
#include <fstream>
#include <map>

#include <fmt/format.h>

#include "grid_signal/iso8601.hpp"

namespace pevsched {
namespace {

nlohmann::json ReadJson(const std::filesystem::path& path) {
  std::ifstream in(path);
  if (!in) return nullptr;
  return nlohmann::json::parse(in, nullptr, false);
}

}  // namespace

bool PollOnce(VtnClient& vtn, const EventRules& rules, double now_unix_s, SignalFile* file) {
  nlohmann::json events;
  std::string error;
  if (!vtn.FetchEvents(&events, &error)) {
    ++file->polls_failed;
    file->last_error = error;
    return false;
  }
  EventRules by_id = rules;  // the VTN lists events by its own id of the program
  by_id.program_id = vtn.program_id();
  const EventBatch batch = ReadEvents(events, by_id);
  file->events = MergeWithLastGood(batch, file->events);
  file->rejected = batch.rejected;
  file->rejected_total += static_cast<int64_t>(batch.rejected.size());
  file->program_id = vtn.program_id();
  file->fetched_unix_s = now_unix_s;
  ++file->polls_ok;
  file->last_error.clear();
  return true;
}

namespace {

// The plan in force at slot k in a station file's "plans" (horizon -> row): the newest row
// starting at or before k, its power at k (0 past its end); nullopt without one.
std::optional<double> PlannedAt(const nlohmann::json& plans, int64_t k) {
  int64_t best = -1;
  double power = 0.0;
  if (!plans.is_object()) return std::nullopt;
  for (const auto& [key, row] : plans.items()) {
    const int64_t h = std::stoll(key);
    if (h > k || h <= best || !row.is_array()) continue;
    best = h;
    const auto at = static_cast<size_t>(k - h);
    power = at < row.size() && row[at].is_number() ? row[at].get<double>() : 0.0;
  }
  if (best < 0) return std::nullopt;
  return power;
}

}  // namespace

std::vector<CommittedSlotReport> SlotsToReport(const std::string& state_dir, int stations, int64_t after) {
  namespace fs = std::filesystem;
  std::map<int64_t, CommittedSlotReport> slots;  // every slot after `after` some station applied
  std::vector<nlohmann::json> files;
  for (int i = 0; i < stations; ++i) {
    files.push_back(ReadJson(fs::path(state_dir) / fmt::format("station_{}.json", i)));
    const nlohmann::json& s = files.back();
    if (!s.is_object() || !s.contains("committed") || !s["committed"].is_object()) return {};
    for (const auto& [key, slot] : s["committed"].items()) {
      const int64_t k = std::stoll(key);
      if (k <= after || !slot.is_object() || !slot.contains("power_kw") || !slot["power_kw"].is_number()) continue;
      CommittedSlotReport& r = slots[k];
      r.slot = k;
      r.stations = stations;
      r.applied_kw += slot["power_kw"].get<double>();
      ++r.stations_applied;
    }
  }
  std::vector<CommittedSlotReport> out;
  for (auto& [k, r] : slots) {
    if (r.stations_applied != stations) break;  // a station has not applied k yet: wait for it
    bool planned = true;
    for (const nlohmann::json& s : files) {
      const auto p = PlannedAt(s.value("plans", nlohmann::json::object()), k);
      planned = planned && p.has_value();
      if (p) r.planned_kw += *p;
    }
    if (planned) out.push_back(r);  // older slots whose plans the files no longer keep are skipped
  }
  return out;
}

nlohmann::json ReportJson(const CommittedSlotReport& r, int64_t fleet_id, double start_unix_s) {
  const nlohmann::json period = {{"start", FormatIsoDateTime(static_cast<int64_t>(start_unix_s))},
                                 {"duration", "PT15M"}};
  const nlohmann::json payloads = {{{"type", "PLANNED_DEMAND"}, {"values", {r.planned_kw}}},
                                   {{"type", "DEMAND"}, {"values", {r.applied_kw}}}};
  return {{"objectType", "REPORT"},
          {"eventID", r.event_id},
          {"clientName", fmt::format("pevsched-fleet-{}", fleet_id)},
          {"reportName", fmt::format("slot {}", r.slot)},
          {"payloadDescriptors",
           {{{"objectType", "REPORT_PAYLOAD_DESCRIPTOR"}, {"payloadType", "PLANNED_DEMAND"}, {"units", "KW"}},
            {{"objectType", "REPORT_PAYLOAD_DESCRIPTOR"}, {"payloadType", "DEMAND"}, {"units", "KW"}}}},
          {"resources",
           {{{"resourceName", "AGGREGATED_REPORT"},
             {"intervalPeriod", period},
             {"intervals", {{{"id", 0}, {"payloads", payloads}}}}}}}};
}

}  // namespace pevsched
