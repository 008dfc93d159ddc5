// One charger's WebSocket connection inside pev-charger (endpoint.cpp): the upgrade checks,
// then frames to and from its ChargePointLink, our CALLs one at a time with a time-out.
#pragma once

#include <map>
#include <memory>
#include <string>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl/context.hpp>

#include "charger/link.hpp"

namespace pevsched::charger {

class ConnectionBase {
 public:
  virtual ~ConnectionBase() = default;
  virtual void Run() = 0;
  virtual void Close() = 0;
  virtual void Commit(const charger::Commit& commit) = 0;
  virtual ocpp::Version Version() const = 0;
};

// What a connection needs from the endpoint: config, the one state and counters, and where to
// report the upgrade's outcome.
class ConnectionHost {
 public:
  virtual ~ConnectionHost() = default;
  virtual const OcppConfig& Config() const = 0;
  virtual ChargerState& State() = 0;
  virtual LinkCounters& Counters() = 0;
  virtual void Save() = 0;
  virtual void Refused(int http_status) = 0;
  virtual void Attached(ConnectionBase* c) = 0;  // upgraded: the charger's link now
  virtual void Detached(ConnectionBase* c) = 0;  // closed
};

std::shared_ptr<ConnectionBase> MakePlainConnection(boost::asio::ip::tcp::socket socket, ConnectionHost* host);
std::shared_ptr<ConnectionBase> MakeTlsConnection(boost::asio::ip::tcp::socket socket, boost::asio::ssl::context& tls,
                                                  ConnectionHost* host);

// The HTTP status refusing an upgrade request, or 0 to accept it (docs/ocpp.md "Connecting"):
// 400 not a WebSocket upgrade or no subprotocol we speak, 404 a path whose last segment is not
// the charge point id, 401 a missing or wrong Basic-auth credential.
int UpgradeRefusal(const std::string& target, const std::string& authorization, const std::string& subprotocols,
                   bool is_upgrade, const OcppConfig& config);

}  // namespace pevsched::charger
