#include "charger/connection.hpp"

#include <deque>
#include <iostream>

#include <boost/asio/steady_timer.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/websocket.hpp>
#include <boost/beast/websocket/ssl.hpp>

#include "charger/endpoint.hpp"
#include "charger/utc_time.hpp"

namespace pevsched::charger {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
namespace websocket = beast::websocket;

bool SameSecret(const std::string& a, const std::string& b) {  // no early exit: timing says nothing
  unsigned diff = static_cast<unsigned>(a.size() ^ b.size());
  for (size_t i = 0; i < a.size() && i < b.size(); ++i) diff |= static_cast<unsigned char>(a[i] ^ b[i]);
  return diff == 0;
}

template <class Next>
class Connection : public ConnectionBase, public std::enable_shared_from_this<Connection<Next>> {
 public:
  template <class... Args>
  Connection(ConnectionHost* host, Args&&... args)
      : host_(host), ws_(std::forward<Args>(args)...), timer_(ws_.get_executor()) {}

  void Run() override {
    beast::get_lowest_layer(ws_).expires_after(std::chrono::seconds(30));
    if constexpr (std::is_same_v<Next, beast::tcp_stream>) {
      ReadRequest();
    } else {
      ws_.next_layer().async_handshake(asio::ssl::stream_base::server,
                                       [self = this->shared_from_this()](beast::error_code ec) {
                                         if (!ec) self->ReadRequest();
                                       });
    }
  }

  void Close() override { beast::get_lowest_layer(ws_).socket().close(); }
  void Commit(const charger::Commit& commit) override {
    if (!link_) return;
    link_->OnCommit(commit);
    Pump();
  }
  ocpp::Version Version() const override { return link_->version(); }

 private:
  void ReadRequest() {
    parser_.emplace();
    parser_->header_limit(8192);
    parser_->body_limit(0);
    http::async_read(ws_.next_layer(), buffer_, *parser_, [self = this->shared_from_this()](beast::error_code ec, size_t) {
      if (!ec) self->OnRequest(self->parser_->release());
    });
  }

  void OnRequest(http::request<http::empty_body> req) {
    const std::string offered(req[http::field::sec_websocket_protocol]);
    const int refusal = UpgradeRefusal(std::string(req.target()), std::string(req[http::field::authorization]), offered,
                                       websocket::is_upgrade(req), host_->Config());
    if (refusal != 0) return Refuse(refusal, req.version());
    const std::string subprotocol = ChooseSubprotocol(offered);
    ws_.set_option(websocket::stream_base::decorator([subprotocol](websocket::response_type& res) {
      res.set(http::field::sec_websocket_protocol, subprotocol);
      res.set(http::field::server, "pev-charger");
    }));
    beast::get_lowest_layer(ws_).expires_never();
    websocket::stream_base::timeout timeouts = websocket::stream_base::timeout::suggested(beast::role_type::server);
    timeouts.idle_timeout = std::chrono::seconds(2 * host_->Config().heartbeat_s);
    timeouts.keep_alive_pings = true;  // a dead charger is found within idle_timeout
    ws_.set_option(timeouts);
    // Frames up to 4x max_frame_bytes reach the parser and get their CALLERROR; beyond that the
    // read itself fails and the connection closes (1009), bounding memory.
    ws_.read_message_max(4 * static_cast<size_t>(host_->Config().max_frame_bytes));
    const ocpp::Version version = *ocpp::VersionFromSubprotocol(subprotocol);
    ws_.async_accept(req, [self = this->shared_from_this(), version](beast::error_code ec) {
      if (!ec) self->OnAccepted(version);
    });
  }

  void Refuse(int status, unsigned http_version) {
    host_->Refused(status);
    auto res = std::make_shared<http::response<http::string_body>>(static_cast<http::status>(status), http_version);
    if (status == 401) res->set(http::field::www_authenticate, "Basic realm=\"pev-charger\"");
    res->set(http::field::connection, "close");
    res->body() = std::to_string(status) + "\n";
    res->prepare_payload();
    http::async_write(ws_.next_layer(), *res, [self = this->shared_from_this(), res](beast::error_code, size_t) {
      beast::error_code ignored;
      beast::get_lowest_layer(self->ws_).socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
    });
  }

  void OnAccepted(ocpp::Version version) {
    link_.emplace(version, host_->Config(), &host_->State(), &host_->Counters(),
                  [host = host_](const ChargerState&) { host->Save(); }, [] { return NowUtc(); });
    std::cerr << "pev-charger: " << host_->Config().charge_point_id << " connected over " << ocpp::ToString(version)
              << "\n";
    link_->OnConnected();
    host_->Attached(this);
    Pump();
    Read();
  }

  void Read() {
    buffer_.clear();
    ws_.async_read(buffer_, [self = this->shared_from_this()](beast::error_code ec, size_t) {
      if (ec) return self->Closed(ec);
      for (std::string& out : self->link_->OnFrame(beast::buffers_to_string(self->buffer_.data()))) self->Send(std::move(out));
      self->Pump();
      self->Read();
    });
  }

  void Closed(beast::error_code ec) {
    std::cerr << "pev-charger: " << host_->Config().charge_point_id << " disconnected: " << ec.message() << "\n";
    timer_.cancel();
    host_->Detached(this);
  }

  // Our next CALL once the last is answered; a time-out sends it again (same uniqueId).
  void Pump() {
    if (link_->CallOutstanding()) return;
    timer_.cancel();
    if (auto call = link_->NextCall()) {
      Send(std::move(*call));
      Arm();
    }
  }

  void Arm() {
    timer_.expires_after(std::chrono::milliseconds(static_cast<int64_t>(host_->Config().call_timeout_s * 1000)));
    timer_.async_wait([self = this->shared_from_this()](beast::error_code ec) {
      if (ec || !self->link_->CallOutstanding()) return;
      if (auto again = self->link_->RetryCall()) {
        self->Send(std::move(*again));
        self->Arm();
      }
    });
  }

  void Send(std::string frame) {
    out_.push_back(std::move(frame));
    if (out_.size() == 1) Write();
  }

  void Write() {
    ws_.text(true);
    ws_.async_write(asio::buffer(out_.front()), [self = this->shared_from_this()](beast::error_code ec, size_t) {
      if (ec) return;
      self->out_.pop_front();
      if (!self->out_.empty()) self->Write();
    });
  }

  ConnectionHost* host_;
  websocket::stream<Next> ws_;
  asio::steady_timer timer_;
  beast::flat_buffer buffer_;
  std::optional<http::request_parser<http::empty_body>> parser_;
  std::optional<ChargePointLink> link_;
  std::deque<std::string> out_;
};

}  // namespace

int UpgradeRefusal(const std::string& target, const std::string& authorization, const std::string& subprotocols,
                   bool is_upgrade, const OcppConfig& config) {
  if (!is_upgrade) return 400;
  const std::string path = target.substr(0, target.find('?'));
  const size_t slash = path.rfind('/');
  if (slash == std::string::npos || path.substr(slash + 1) != config.charge_point_id) return 404;
  // RFC 7617: the scheme is case-insensitive.
  std::string given = authorization;
  if (given.size() > 6 && strncasecmp(given.c_str(), "basic ", 6) == 0) given.replace(0, 6, "Basic ");
  if (!SameSecret(given, BasicAuthorization(config.charge_point_id, config.password))) return 401;
  if (ChooseSubprotocol(subprotocols).empty()) return 400;
  return 0;
}

std::shared_ptr<ConnectionBase> MakePlainConnection(asio::ip::tcp::socket socket, ConnectionHost* host) {
  return std::make_shared<Connection<beast::tcp_stream>>(host, std::move(socket));
}

std::shared_ptr<ConnectionBase> MakeTlsConnection(asio::ip::tcp::socket socket, asio::ssl::context& tls,
                                                  ConnectionHost* host) {
  return std::make_shared<Connection<beast::ssl_stream<beast::tcp_stream>>>(host, std::move(socket), tls);
}

}  // namespace pevsched::charger
