#include "transport/udpm_url.hpp"

#include <charconv>
#include <cstdlib>

namespace pevsched {

namespace {
constexpr const char* kLcmDefaultUrl = "udpm://239.255.76.67:7667?ttl=0";
}

std::string ResolveLcmUrl(const std::string& url) {
  if (!url.empty()) return url;
  const char* env = std::getenv("LCM_DEFAULT_URL");
  return env && *env ? env : kLcmDefaultUrl;
}

std::string UdpmUrl::ToString() const {
  std::string s = "udpm://" + address + ":" + std::to_string(port);
  if (!options.empty()) s += "?" + options;
  return s;
}

std::optional<UdpmUrl> ParseUdpmUrl(const std::string& raw) {
  const std::string url = ResolveLcmUrl(raw);
  const std::string scheme = "udpm://";
  if (url.rfind(scheme, 0) != 0) return std::nullopt;
  const size_t q = url.find('?', scheme.size());
  const std::string host = url.substr(scheme.size(), q == std::string::npos ? q : q - scheme.size());
  const size_t colon = host.rfind(':');
  if (colon == std::string::npos || colon == 0) return std::nullopt;
  UdpmUrl u;
  u.address = host.substr(0, colon);
  const std::string port = host.substr(colon + 1);
  const auto [end, ec] = std::from_chars(port.data(), port.data() + port.size(), u.port);
  if (ec != std::errc() || end != port.data() + port.size() || u.port <= 0 || u.port > 65535)
    return std::nullopt;
  if (q != std::string::npos) u.options = url.substr(q + 1);
  return u;
}

}  // namespace pevsched
