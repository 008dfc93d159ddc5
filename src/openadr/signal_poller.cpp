#include "openadr/signal_poller.hpp"

#include <filesystem>
#include <fstream>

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
  const EventBatch batch = ReadEvents(events, rules);
  file->events = MergeWithLastGood(batch, file->events);
  file->rejected = batch.rejected;
  file->rejected_total += static_cast<int64_t>(batch.rejected.size());
  file->program_id = vtn.program_id();
  file->fetched_unix_s = now_unix_s;
  ++file->polls_ok;
  file->last_error.clear();
  return true;
}

std::optional<CommittedSlotReport> ReadCommittedSlot(const std::string& state_dir, int stations,
                                                      const SignalFile& file) {
  namespace fs = std::filesystem;
  const nlohmann::json grid = ReadJson(fs::path(state_dir) / "grid.json");
  if (!grid.is_object() || !grid.value("committed", false) || !grid.contains("horizon")) return std::nullopt;
  CommittedSlotReport r;
  r.slot = grid["horizon"].get<int64_t>();
  r.stations = stations;
  for (const auto& row : grid.value("x_kw", nlohmann::json::array()))
    if (row.is_array() && !row.empty() && row[0].is_number()) r.planned_kw += row[0].get<double>();
  const nlohmann::json signal = grid.value("signal", nlohmann::json::object());
  const nlohmann::json cap_event = signal.value("cap_event", nlohmann::json::array());
  if (!cap_event.empty() && cap_event[0].is_string()) r.event_id = cap_event[0].get<std::string>();
  if (r.event_id.empty() && !file.events.empty()) r.event_id = file.events.front().value("id", std::string());
  const std::string key = std::to_string(r.slot);
  for (int i = 0; i < stations; ++i) {
    const nlohmann::json s = ReadJson(fs::path(state_dir) / fmt::format("station_{}.json", i));
    if (!s.is_object() || !s.contains("committed") || !s["committed"].contains(key)) continue;
    const nlohmann::json& slot = s["committed"][key];
    if (slot.is_object() && slot.contains("power_kw") && slot["power_kw"].is_number()) {
      r.applied_kw += slot["power_kw"].get<double>();
      ++r.stations_applied;
    }
  }
  return r;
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
