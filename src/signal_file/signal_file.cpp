#include "signal_file/signal_file.hpp"

#include <cmath>
#include <filesystem>

#include "config/json_file.hpp"
#include "io/output_dir.hpp"

namespace pevsched {

nlohmann::json ToJson(const SignalFile& f) {
  nlohmann::json rejected = nlohmann::json::array();
  for (const RejectedEvent& r : f.rejected) rejected.push_back({{"id", r.id}, {"why", r.why}});
  return {{"source", "openadr3"},
          {"program", f.program},
          {"program_id", f.program_id},
          {"fetched_unix_s", std::isnan(f.fetched_unix_s) ? nlohmann::json(nullptr) : nlohmann::json(f.fetched_unix_s)},
          {"events", f.events},
          {"rejected", rejected},
          {"rejected_total", f.rejected_total},
          {"polls_ok", f.polls_ok},
          {"polls_failed", f.polls_failed},
          {"last_error", f.last_error}};
}

void WriteSignalFile(const std::string& path, const SignalFile& f) { WriteFileAtomic(path, ToJson(f).dump(1) + "\n"); }

SignalFile ReadSignalFile(const std::string& path) {
  const JsonFile file = JsonFile::Read(path);
  const nlohmann::json& j = file.root();
  auto fail = [&](const std::string& key, const std::string& why) { throw ConfigError(path, 0, key, why); };
  if (!j.is_object() || j.value("source", std::string()) != "openadr3")
    fail("source", "expected a signal file of pev-signals (source: openadr3)");
  SignalFile f;
  for (const char* key : {"program", "program_id", "last_error"})
    if (!j.contains(key) || !j[key].is_string()) fail(key, "expected a string");
  f.program = j["program"].get<std::string>();
  f.program_id = j["program_id"].get<std::string>();
  f.last_error = j["last_error"].get<std::string>();
  const nlohmann::json& fetched = j.contains("fetched_unix_s") ? j["fetched_unix_s"] : nlohmann::json();
  if (fetched.is_number()) f.fetched_unix_s = fetched.get<double>();
  else if (!fetched.is_null()) fail("fetched_unix_s", "expected seconds since the epoch or null");
  if (!j.contains("events") || !j["events"].is_array()) fail("events", "expected an array of events");
  f.events = j["events"].get<std::vector<nlohmann::json>>();
  for (const char* key : {"rejected_total", "polls_ok", "polls_failed"})
    if (!j.contains(key) || !j[key].is_number_integer()) fail(key, "expected an integer");
  f.rejected_total = j["rejected_total"].get<int64_t>();
  f.polls_ok = j["polls_ok"].get<int64_t>();
  f.polls_failed = j["polls_failed"].get<int64_t>();
  return f;
}

LoadedSignal LoadSignal(const OpenAdrOptions& options, double now_unix_s) {
  LoadedSignal s;
  s.enabled = true;
  s.file = options.signal_file;
  s.policy = options.policy;
  s.now_unix_s = now_unix_s;
  s.fallback_tariff = options.fallback_tariff;
  if (!std::filesystem::exists(options.signal_file)) return s;
  const SignalFile f = ReadSignalFile(options.signal_file);
  s.fetched_unix_s = f.fetched_unix_s;
  EventRules by_id = options.rules;  // the events name the program by the VTN's id for it
  by_id.program_id = f.program_id;
  const EventBatch batch = ReadEvents(nlohmann::json(f.events), by_id);
  if (!batch.rejected.empty())
    throw ConfigError(options.signal_file, 0, "events." + batch.rejected.front().id,
                      "an event in force fails the config's rules: " + batch.rejected.front().why);
  s.events = batch.events;
  return s;
}

}  // namespace pevsched
