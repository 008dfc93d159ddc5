#include "charger/charger_state.hpp"

#include <filesystem>

#include <fmt/format.h>
#include <nlohmann/json.hpp>

#include "config/json_file.hpp"
#include "io/output_dir.hpp"

namespace pevsched::charger {
namespace {

constexpr int64_t kMaxUtc = 253402300799;  // 9999-12-31T23:59:59Z
constexpr double kMaxRegisterWh = 1e12;

nlohmann::json Readings(const Transaction& t) {
  nlohmann::json out = nlohmann::json::array();
  for (const auto& [utc, wh] : t.readings) out.push_back({utc, wh});
  return out;
}

// "readings": [[utc, Wh], ...] in time order (a file without it has none).
void ReadReadings(const JsonFile& f, const JsonFile::Keys& at, Transaction* t) {
  if (!f.At(at).contains("readings")) return;
  JsonFile::Keys key = at;
  key.push_back("readings");
  const nlohmann::json& list = f.At(key);
  if (!list.is_array() || list.size() > 100000) f.Fail(key, "a list of at most 100000 [utc, Wh] readings");
  for (size_t r = 0; r < list.size(); ++r) {
    auto item = [&](const char* index) {
      JsonFile::Keys k = key;
      k.push_back(std::to_string(r));
      if (index[0] != '\0') k.emplace_back(index);
      return k;
    };
    if (!list[r].is_array() || list[r].size() != 2) f.Fail(item(""), "[utc, Wh]");
    const int64_t utc = f.Integer(item("0"), 0, kMaxUtc);
    t->readings[utc] = f.Number(item("1"), 0, kMaxRegisterWh, "Wh");
  }
}

nlohmann::json ToJson(const Transaction& t) {
  return {{"connector", t.connector}, {"started_utc", t.started_utc}, {"meter_start_wh", t.meter_start_wh},
          {"register_wh", t.register_wh}, {"register_utc", t.register_utc}, {"ended_utc", t.ended_utc}, {"departure_utc", t.departure_utc},
          {"need_wh", t.need_wh}, {"needs_source", t.needs_source}, {"ev_max_w", t.ev_max_w}, {"profile_id", t.profile_id},
          {"over_limit_samples", t.over_limit_samples},
          {"uncontrolled", t.uncontrolled}, {"energy_wh", t.EnergyWh()}, {"readings", Readings(t)}};
}

Transaction FromJson(const JsonFile& f, const std::string& id) {
  const JsonFile::Keys at{"transactions", id};
  f.Object(at, {"connector", "started_utc", "meter_start_wh", "register_wh", "register_utc", "ended_utc", "departure_utc", "need_wh",
                "needs_source", "ev_max_w", "profile_id", "over_limit_samples", "uncontrolled", "energy_wh", "readings"});
  auto key = [&](const char* k) {
    JsonFile::Keys p = at;
    p.push_back(k);
    return p;
  };
  Transaction t;
  t.id = id;
  t.connector = static_cast<int>(f.Integer(key("connector"), 0, 1000));
  t.started_utc = f.Integer(key("started_utc"), 0, kMaxUtc);
  t.meter_start_wh = f.Number(key("meter_start_wh"), -1, kMaxRegisterWh, "Wh (-1: not known yet)");
  t.register_wh = f.Number(key("register_wh"), -1, kMaxRegisterWh, "Wh (-1: no reading yet)");
  t.register_utc = f.Integer(key("register_utc"), 0, kMaxUtc);
  t.ended_utc = f.Integer(key("ended_utc"), 0, kMaxUtc);
  t.departure_utc = f.Integer(key("departure_utc"), 0, kMaxUtc);
  t.need_wh = f.Number(key("need_wh"), 0, kMaxRegisterWh, "Wh");
  t.needs_source = f.String(key("needs_source"));
  if (t.needs_source != "charger" && t.needs_source != "declared" && t.needs_source != "default")
    f.Fail(key("needs_source"), "charger, declared or default");
  if (f.At(at).contains("ev_max_w")) t.ev_max_w = f.Number(key("ev_max_w"), 0, 1e7, "W (0: not known)");
  t.profile_id = static_cast<int>(f.Integer(key("profile_id"), 0, 1 << 30));
  t.over_limit_samples = static_cast<int>(f.Integer(key("over_limit_samples"), 0, 1 << 30));
  t.uncontrolled = f.Boolean(key("uncontrolled"));
  ReadReadings(f, at, &t);
  return t;
}

}  // namespace

const Transaction* ChargerState::OpenOn(int connector) const {
  for (const auto& [id, t] : transactions)
    if (t.Open() && t.connector == connector) return &t;
  return nullptr;
}

Transaction* ChargerState::OpenOn(int connector) {
  return const_cast<Transaction*>(std::as_const(*this).OpenOn(connector));
}

std::string ChargerStatePath(const std::string& dir, int station) {
  return (std::filesystem::path(dir) / fmt::format("charger_{}.json", station)).string();
}

ChargerState LoadChargerState(const std::string& dir, int station, const std::string& charge_point_id) {
  ChargerState s;
  s.station = station;
  s.charge_point_id = charge_point_id;
  const std::string path = ChargerStatePath(dir, station);
  if (!std::filesystem::exists(path)) return s;
  const JsonFile f = JsonFile::Read(path);
  f.Object({}, {"station", "charge_point_id", "next_transaction_id", "next_profile_id", "verified", "transactions"});
  if (f.Integer({"station"}, 0, 100000) != station) f.Fail({"station"}, fmt::format("{}, this file's station", station));
  if (charge_point_id.empty()) s.charge_point_id = f.String({"charge_point_id"});
  else if (f.String({"charge_point_id"}) != charge_point_id)
    f.Fail({"charge_point_id"}, fmt::format("\"{}\", the configured charge_point_id", charge_point_id));
  s.next_transaction_id = f.Integer({"next_transaction_id"}, 1, int64_t{1} << 31);
  s.next_profile_id = static_cast<int>(f.Integer({"next_profile_id"}, 100, 1 << 30));
  // Absent in files written before it existed: not verified.
  if (f.At({}).contains("verified")) s.verified = f.Boolean({"verified"});
  for (const auto& [id, value] : f.Object({"transactions"}, {}).items()) s.transactions[id] = FromJson(f, id);
  return s;
}

void SaveChargerState(const std::string& dir, const ChargerState& s) {
  nlohmann::json tx = nlohmann::json::object();
  for (const auto& [id, t] : s.transactions) tx[id] = ToJson(t);
  const nlohmann::json j = {{"station", s.station}, {"charge_point_id", s.charge_point_id},
                            {"next_transaction_id", s.next_transaction_id}, {"next_profile_id", s.next_profile_id},
                            {"verified", s.verified}, {"transactions", tx}};
  WriteFileAtomic(ChargerStatePath(dir, s.station), j.dump(2) + "\n");
}

std::string CountersPath(const std::string& dir, int station) {
  return (std::filesystem::path(dir) / fmt::format("charger_{}.counters.json", station)).string();
}

bool ChargerOnline(const std::string& dir, int station, int64_t now_utc, int stale_after_s) {
  const std::string path = CountersPath(dir, station);
  if (!std::filesystem::exists(path)) return false;
  const JsonFile f = JsonFile::Read(path);
  const bool connected = f.Boolean({"connected"});
  const int64_t written = f.Integer({"written_utc"}, 0, kMaxUtc);
  return connected && now_utc - written <= stale_after_s;
}

}  // namespace pevsched::charger
