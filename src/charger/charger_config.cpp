#include "charger/charger_config.hpp"

#include <fstream>
#include <regex>
#include <sstream>

#include <boost/asio/ip/address.hpp>
#include <fmt/format.h>

namespace pevsched::charger {
namespace {

int IntIn(const ConfigNode& n, const std::string& key, int64_t fallback, int64_t lo, int64_t hi) {
  const int64_t v = n.Int(key, fallback);
  if (v < lo || v > hi) n.Fail(key, fmt::format("expected an integer in [{}, {}], got {}", lo, hi, v));
  return static_cast<int>(v);
}

double PositiveIn(const ConfigNode& n, const std::string& key, double fallback, double hi) {
  const double v = n.Double(key, fallback);
  if (!(v > 0 && v <= hi)) n.Fail(key, fmt::format("expected a number in (0, {}], got {}", hi, v));
  return v;
}

// The file beside the config when relative, so a config and its secrets travel together.
std::string Beside(const ConfigNode& n, const std::string& file) {
  if (file.empty() || file.front() == '/') return file;
  const auto slash = n.source_file().rfind('/');
  return slash == std::string::npos ? file : n.source_file().substr(0, slash + 1) + file;
}

std::string ReadSecret(const ConfigNode& n, const std::string& key) {
  const std::string path = Beside(n, n.String(key));
  std::ifstream in(path);
  if (!in) n.Fail(key, fmt::format("a readable file, cannot read {}", path));
  std::stringstream text;
  text << in.rdbuf();
  std::string secret = text.str();
  while (!secret.empty() && (secret.back() == '\n' || secret.back() == '\r')) secret.pop_back();
  // OCPP 1.6 security whitepaper / 2.0.1 A00.FR.205: BasicAuthPassword is 16 to 40 characters.
  if (secret.size() < 16 || secret.size() > 40)
    n.Fail(key, fmt::format("a password of 16 to 40 characters in {}, it has {}", path, secret.size()));
  return secret;
}

void ReadIdentity(const ConfigNode& n, OcppConfig* c) {
  c->listen_address = n.String("listen_address", c->listen_address);
  boost::system::error_code ec;
  boost::asio::ip::make_address(c->listen_address, ec);
  if (ec) n.Fail("listen_address", "an IPv4 or IPv6 address such as 127.0.0.1 or 0.0.0.0");
  c->port = IntIn(n, "port", -1, 1, 65535);
  c->charge_point_id = n.String("charge_point_id");
  // OCPP 2.0.1 Part 4 §3.1.1: identity string[48], no ':' (Basic auth) and URL-safe.
  static const std::regex kId("[A-Za-z0-9._~-]{1,48}");
  if (!std::regex_match(c->charge_point_id, kId))
    n.Fail("charge_point_id", "1 to 48 characters of A-Z a-z 0-9 . _ ~ -");
  c->station = IntIn(n, "station", 0, 0, 100000);
}

void ReadCharger(const ConfigNode& n, OcppConfig* c) {
  const std::string unit = n.String("rate_unit", "W");
  if (unit != "W" && unit != "A") n.Fail("rate_unit", "W or A");
  c->rate_unit = unit == "W" ? RateUnit::kW : RateUnit::kA;
  c->phases = IntIn(n, "phases", 3, 1, 3);
  if (c->phases == 2) n.Fail("phases", "1 or 3");
  c->voltage_v = PositiveIn(n, "voltage_v", 230.0, 1000.0);
  c->stack_level = IntIn(n, "stack_level", 1, 1, 100);
  c->max_periods = IntIn(n, "max_periods", 24, 1, 1024);
  c->safe_share_kw = n.Double("safe_share_kw");
  if (!(c->safe_share_kw >= 0 && c->safe_share_kw <= 1000)) n.Fail("safe_share_kw", "a number in [0, 1000] kW");
  c->min_current_a = n.Double("min_current_a", 0.0);
  if (!(c->min_current_a >= 0 && c->min_current_a <= 80)) n.Fail("min_current_a", "a number in [0, 80] A per phase");
  c->heartbeat_s = IntIn(n, "heartbeat_s", 300, 10, 86400);
  c->meter_interval_s = IntIn(n, "meter_interval_s", 0, 0, 3600);
  c->call_timeout_s = PositiveIn(n, "call_timeout_s", 30.0, 600.0);
  c->max_frame_bytes = IntIn(n, "max_frame_bytes", 65536, 1024, 1 << 24);
  c->default_departure_h = PositiveIn(n, "default_departure_h", 8.0, 72.0);
  c->default_energy_kwh = PositiveIn(n, "default_energy_kwh", 20.0, 200.0);
  c->slot_minutes = IntIn(n, "slot_minutes", 15, 1, 60);
}

void ReadSecurity(const ConfigNode& n, OcppConfig* c, bool allow_insecure_flag) {
  c->security_profile = IntIn(n, "security_profile", 2, 1, 2);
  c->allow_insecure = n.Bool("allow_insecure", false) || allow_insecure_flag;
  c->password_file = n.String("password_file");
  c->password = ReadSecret(n, "password_file");
  if (c->security_profile == 1 && !c->allow_insecure && !IsLoopback(c->listen_address))
    n.Fail("security_profile", "2 (TLS) off loopback; profile 1 sends the password in clear "
                               "(set allow_insecure: true or pass --allow-insecure to accept that)");
  if (c->security_profile == 2) {
    c->tls_cert_file = Beside(n, n.String("tls_cert_file"));
    c->tls_key_file = Beside(n, n.String("tls_key_file"));
    for (const auto& [key, path] : {std::pair{"tls_cert_file", c->tls_cert_file}, {"tls_key_file", c->tls_key_file}})
      if (!std::ifstream(path)) n.Fail(key, fmt::format("a readable PEM file, cannot read {}", path));
  }
}

}  // namespace

bool IsLoopback(const std::string& address) {
  if (address == "localhost") return true;
  boost::system::error_code ec;
  const auto a = boost::asio::ip::make_address(address, ec);
  return !ec && a.is_loopback();
}

std::string ToString(RateUnit unit) { return unit == RateUnit::kW ? "W" : "A"; }

OcppConfig LoadOcppConfig(const ConfigNode& root, bool allow_insecure_flag) {
  const ConfigNode n = root.Child("ocpp");
  OcppConfig c;
  ReadIdentity(n, &c);
  ReadCharger(n, &c);
  ReadSecurity(n, &c, allow_insecure_flag);
  n.RejectUnknownKeys();
  root.RejectUnknownKeys();
  return c;
}

nlohmann::json Describe(const OcppConfig& c) {
  return {{"listen_address", c.listen_address}, {"port", c.port}, {"charge_point_id", c.charge_point_id},
          {"url", fmt::format("{}://{}:{}/{}", c.security_profile == 2 ? "wss" : "ws", c.listen_address, c.port,
                              c.charge_point_id)},
          {"subprotocols", {"ocpp1.6", "ocpp2.0.1"}}, {"rate_unit", ToString(c.rate_unit)},
          {"phases", c.phases}, {"voltage_v", c.voltage_v}, {"stack_level", c.stack_level},
          {"max_periods", c.max_periods}, {"safe_share_kw", c.safe_share_kw}, {"min_current_a", c.min_current_a}, {"heartbeat_s", c.heartbeat_s},
          {"meter_interval_s", c.meter_interval_s},
          {"security_profile", c.security_profile}, {"allow_insecure", c.allow_insecure},
          {"password_file", c.password_file}, {"password_length", c.password.size()},
          {"tls_cert_file", c.tls_cert_file}, {"tls_key_file", c.tls_key_file},
          {"call_timeout_s", c.call_timeout_s}, {"max_frame_bytes", c.max_frame_bytes}, {"station", c.station},
          {"default_departure_h", c.default_departure_h}, {"default_energy_kwh", c.default_energy_kwh},
          {"slot_minutes", c.slot_minutes}};
}

}  // namespace pevsched::charger
