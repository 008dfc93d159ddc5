// pev-charger's network side: one TCP port, optional TLS (security profile 2), the HTTP
// upgrade refused unless the path is /<charge_point_id> (404) and the Basic-auth credential
// matches (401), the subprotocol chosen from the charger's list (ocpp2.0.1 or ocpp1.6, else
// 400), then one ChargePointLink per connection over Boost.Beast. docs/ocpp.md "pev-charger".
#pragma once

#include <memory>
#include <string>

#include <boost/asio/io_context.hpp>

#include "charger/charger_config.hpp"

namespace pevsched::charger {

struct EndpointPaths {
  std::string state_dir;    // charger_<station>.json and its counters
  std::string commit_file;  // polled every 0.2 s for a new commit ("" = none)
};

class Endpoint {
 public:
  Endpoint(boost::asio::io_context& io, const OcppConfig& config, EndpointPaths paths);
  ~Endpoint();
  void Start();  // binds and listens (throws std::runtime_error when it cannot)
  unsigned short port() const;
  void Flush();  // the counters file now (after the io_context stopped)

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// "Basic base64(id:password)", the Authorization header a charge point sends (RFC 7617).
std::string BasicAuthorization(const std::string& id, const std::string& password);
// The subprotocol to answer from the client's Sec-WebSocket-Protocol list ("" when none fits):
// the first of the client's, in its order, that we speak.
std::string ChooseSubprotocol(const std::string& offered);

}  // namespace pevsched::charger
