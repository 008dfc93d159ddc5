#include "spy/spy_types.hpp"

#include <array>

#include <fmt/format.h>

#include "transport/auth_envelope.hpp"
#include "protocol/codec.hpp"

namespace pev {
// Field-by-field JSON for the generated types, in .lcm order. When a .lcm file gains a field,
// add it here (the decode test checks every field name).
void to_json(nlohmann::json& j, const header_t& m) {
  j = {{"fleet_id", m.fleet_id}, {"horizon_id", m.horizon_id}, {"sender_id", m.sender_id},
       {"iteration", m.iteration}, {"seq", m.seq}};
}
void to_json(nlohmann::json& j, const horizon_t& m) {
  j = {{"header", m.header},   {"slots", m.slots},     {"available_kw", m.available_kw},
       {"seed", m.seed},       {"stations", m.stations}, {"config_hash", m.config_hash},
       {"start", m.start},     {"present", m.present}, {"signal_stale", m.signal_stale},
       {"cap_source", m.cap_source}, {"cap_event", m.cap_event}, {"price_event", m.price_event},
       {"signal_cap_kw", m.signal_cap_kw}, {"grid_price", m.grid_price},
       {"num_events", m.num_events}, {"event_id", m.event_id}};
}
void to_json(nlohmann::json& j, const agent_problem_t& m) {
  j = {{"header", m.header},
       {"family", m.family},
       {"slots", m.slots},
       {"a", m.a},
       {"active", m.active},
       {"x0", m.x0},
       {"price_per_kwh", m.price_per_kwh},
       {"slot_h", m.slot_h},
       {"gamma", m.gamma},
       {"eta", m.eta},
       {"energy_weight", m.energy_weight},
       {"num_targets", m.num_targets},
       {"target_from_slot", m.target_from_slot},
       {"target_to_slot", m.target_to_slot},
       {"target_energy_kwh", m.target_energy_kwh},
       {"target_p_max_kw", m.target_p_max_kw},
       {"target_value_per_kwh", m.target_value_per_kwh},
       {"penalty_kind", m.penalty_kind},
       {"penalty_weight", m.penalty_weight},
       {"grid_mode", m.grid_mode},
       {"grid_quadratic", m.grid_quadratic},
       {"grid_sigma", m.grid_sigma}};
}
void to_json(nlohmann::json& j, const gradient_t& m) {
  j = {{"header", m.header},       {"slots", m.slots},
       {"num_active", m.num_active}, {"z", m.z},
       {"x", m.x},                 {"f", m.f},
       {"num_spread", m.num_spread}, {"spread_hi", m.spread_hi},
       {"spread_lo", m.spread_lo}, {"finished", m.finished},
       {"criterion", m.criterion}, {"num_echoes", m.num_echoes},
       {"echo_owner", m.echo_owner}, {"echo_applied", m.echo_applied}};
}
void to_json(nlohmann::json& j, const flux_t& m) {
  j = {{"header", m.header}, {"slots", m.slots}, {"num_active", m.num_active}, {"num_edges", m.num_edges},
       {"peer", m.peer},     {"cumulative", m.cumulative}, {"last", m.last}};
}
void to_json(nlohmann::json& j, const allocation_t& m) {
  j = {{"header", m.header},           {"slots", m.slots},     {"x", m.x},
       {"f", m.f},                     {"iterations", m.iterations},
       {"termination", m.termination}, {"num_edges", m.num_edges},
       {"peer", m.peer},               {"owner", m.owner},     {"applied", m.applied}};
}
void to_json(nlohmann::json& j, const plan_t& m) {
  j = {{"header", m.header},       {"slots", m.slots},
       {"stations", m.stations},   {"x", m.x},
       {"s", m.s},                 {"balance_error_rel", m.balance_error_rel},
       {"projection_kw", m.projection_kw}, {"projection_total_kw", m.projection_total_kw},
       {"committed", m.committed}, {"reason", m.reason}};
}
void to_json(nlohmann::json& j, const benchmark_t& m) {
  j = {{"header", m.header}, {"slots", m.slots},   {"agents", m.agents},
       {"f_star", m.f_star}, {"x_star", m.x_star}, {"lambda_star", m.lambda_star},
       {"status", m.status}, {"solve_s", m.solve_s}};
}
}  // namespace pev

namespace pevsched {
namespace {

struct KnownType {
  int64_t hash;
  std::string_view name;
};

// getHash() is computed at run time by lcm-gen's code, hence a function-local static.
const std::array<KnownType, 8>& KnownTypes() {
  static const std::array<KnownType, 8> types = {{
      {pev::header_t::getHash(), "header_t"},
      {pev::horizon_t::getHash(), "horizon_t"},
      {pev::agent_problem_t::getHash(), "agent_problem_t"},
      {pev::gradient_t::getHash(), "gradient_t"},
      {pev::flux_t::getHash(), "flux_t"},
      {pev::allocation_t::getHash(), "allocation_t"},
      {pev::plan_t::getHash(), "plan_t"},
      {pev::benchmark_t::getHash(), "benchmark_t"},
  }};
  return types;
}

template <class T>
bool DecodeAs(const void* data, size_t size, nlohmann::json* out, pev::header_t* header) {
  T m;
  if (!Decode(data, size, &m)) return false;
  *out = m;
  if constexpr (std::is_same_v<T, pev::header_t>) {
    *header = m;
  } else {
    *header = m.header;
  }
  return true;
}

}  // namespace

// header_t's fields, from a run-time type's decoded `header` member, if it has them all.
bool HeaderFromJson(const nlohmann::json& msg, pev::header_t* h) {
  const auto it = msg.find("header");
  if (it == msg.end() || !it->is_object()) return false;
  const nlohmann::json& j = *it;
  for (const char* k : {"fleet_id", "horizon_id", "sender_id", "iteration", "seq"})
    if (!j.contains(k) || !j[k].is_number_integer()) return false;
  h->fleet_id = j["fleet_id"].get<int64_t>();
  h->horizon_id = j["horizon_id"].get<int64_t>();
  h->sender_id = static_cast<int32_t>(j["sender_id"].get<int64_t>());
  h->iteration = static_cast<int32_t>(j["iteration"].get<int64_t>());
  h->seq = j["seq"].get<int64_t>();
  return true;
}

std::string_view TypeNameForHash(int64_t hash, const LcmTypes* extra) {
  for (const KnownType& t : KnownTypes())
    if (t.hash == hash) return t.name;
  if (extra != nullptr)
    if (const LcmStruct* s = extra->FindByFingerprint(hash)) return s->full_name;
  return {};
}

std::string UnknownTypeLabel(int64_t hash) {
  return fmt::format("?? {:016x}", static_cast<uint64_t>(hash));
}

bool CheaplyDecodable(int64_t hash, const void* data, size_t size, const LcmTypes* extra) {
  const std::string_view name = TypeNameForHash(hash);
  if (name.empty()) return extra != nullptr && extra->Decode(data, size, nullptr);
  if (size > kMaxMessageBytes) return false;
  // A fleet log is mostly sealed: the trailer's magic (a 4-byte compare) says which walk to try
  // first, so each message is walked once.
  SealedView sealed;
  if (SplitSealed(data, size, &sealed) && LayoutPlausible(name, sealed.payload, sealed.payload_size)) return true;
  return LayoutPlausible(name, data, size);
}

bool DecodeToJson(const void* data, size_t size, nlohmann::json* out, pev::header_t* header,
                  const LcmTypes* extra, bool* has_header) {
  int64_t hash = 0;
  if (!ReadFingerprint(data, size, &hash)) return false;
  const std::string_view name = TypeNameForHash(hash);
  if (has_header != nullptr) *has_header = !name.empty();
  if (name.empty()) {
    if (extra == nullptr || !extra->Decode(data, size, out)) return false;
    *header = pev::header_t{};
    const bool found = HeaderFromJson(*out, header);
    if (has_header != nullptr) *has_header = found;
    return true;
  }
  if (name == "header_t") return DecodeAs<pev::header_t>(data, size, out, header);
  if (name == "horizon_t") return DecodeAs<pev::horizon_t>(data, size, out, header);
  if (name == "agent_problem_t") return DecodeAs<pev::agent_problem_t>(data, size, out, header);
  if (name == "gradient_t") return DecodeAs<pev::gradient_t>(data, size, out, header);
  if (name == "flux_t") return DecodeAs<pev::flux_t>(data, size, out, header);
  if (name == "allocation_t") return DecodeAs<pev::allocation_t>(data, size, out, header);
  if (name == "plan_t") return DecodeAs<pev::plan_t>(data, size, out, header);
  if (name == "benchmark_t") return DecodeAs<pev::benchmark_t>(data, size, out, header);
  return false;
}

}  // namespace pevsched
