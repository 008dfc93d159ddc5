// grid.signals' openadr: section (docs/config.md "config/fleet.yaml keys"): read strictly, every
// error naming the file, the line and the key.
#include <cmath>
#include <utility>

#include "config/limits.hpp"
#include "charging/config/fleet_config.hpp"

namespace pevsched {
namespace {

double Positive(const ConfigNode& n, const std::string& key, double fallback, double at_most) {
  const double v = n.Double(key, fallback);
  if (!(v > 0.0) || !std::isfinite(v)) n.Fail(key, "expected a finite number > 0");
  n.RequireAtMost(key, v, at_most, "");
  return v;
}

double Required(const ConfigNode& n, const std::string& key, double at_most) {
  if (!n.Has(key)) n.Fail(key, "required with grid.signals: openadr3");
  const double v = n.Double(key);
  if (!(v >= 0.0) || !std::isfinite(v)) n.Fail(key, "expected a finite number >= 0 (kW)");
  n.RequireAtMost(key, v, at_most, "kW");
  return v;
}

// client_id and client_secret from a YAML file of its own (kept out of the fleet config).
void ReadCredentials(const ConfigNode& n, OpenAdrOptions* o) {
  const std::string file = n.String("credentials_file");
  const ConfigNode creds = ConfigNode::Load(file, {});
  o->client_id = creds.String("client_id");
  o->client_secret = creds.String("client_secret");
  creds.RejectUnknownKeys();
}

}  // namespace

void ReadOpenAdrSection(const ConfigNode& n, OpenAdrOptions* o) {
  for (const char* key : {"url", "program", "signal_file"})
    if (!n.Has(key)) n.Fail(key, "required with grid.signals: openadr3");
  o->url = n.String("url");
  o->token_url = n.String("token_url", "");
  const std::pair<const char*, const std::string*> urls[] = {{"url", &o->url}, {"token_url", &o->token_url}};
  for (const auto& [key, value] : urls)
    if (!value->empty() && value->rfind("http://", 0) != 0 && value->rfind("https://", 0) != 0)
      n.Fail(key, "expected a URL http://host[:port][/path] or https://..., got '" + *value + "'");
  o->program = n.String("program");
  o->signal_file = n.String("signal_file");
  if (n.Has("credentials_file")) {
    if (n.Has("client_id") || n.Has("client_secret"))
      n.Fail("credentials_file", "give either credentials_file or client_id and client_secret");
    ReadCredentials(n, o);
  } else {
    if (!n.Has("client_id") || !n.Has("client_secret"))
      n.Fail("client_id", "client_id and client_secret (or credentials_file) are required with grid.signals: openadr3");
    o->client_id = n.String("client_id");
    o->client_secret = n.String("client_secret");
  }
  o->poll_interval_s = Positive(n, "poll_interval_s", o->poll_interval_s, 3600.0);
  o->timeout_s = Positive(n, "timeout_s", o->timeout_s, 600.0);
  o->policy.stale_after_s = Positive(n, "stale_after_s", o->policy.stale_after_s, 7 * 86400.0);
  if (o->policy.stale_after_s < o->poll_interval_s)
    n.Fail("stale_after_s", "expected at least poll_interval_s (every poll would find the signal stale)");
  o->policy.default_cap_kw = Required(n, "default_cap_kw", limits::kMaxTransformerKw);
  o->policy.safe_cap_kw = Required(n, "safe_cap_kw", limits::kMaxTransformerKw);
  o->rules.cap_max_kw = limits::kMaxTransformerKw;
  o->rules.currency = n.String("currency", o->rules.currency);
  o->rules.price_min_per_kwh = n.Double("price_min_per_kwh", o->rules.price_min_per_kwh);
  o->rules.price_max_per_kwh = n.Double("price_max_per_kwh", o->rules.price_max_per_kwh);
  if (!std::isfinite(o->rules.price_min_per_kwh) || !std::isfinite(o->rules.price_max_per_kwh) ||
      !(o->rules.price_min_per_kwh < o->rules.price_max_per_kwh))
    n.Fail("price_max_per_kwh", "expected finite price_min_per_kwh < price_max_per_kwh");
  o->fallback_tariff = n.String("fallback_tariff", o->fallback_tariff);
  n.RejectUnknownKeys();
}

}  // namespace pevsched
