#include "charger/endpoint.hpp"

#include <filesystem>
#include <iostream>

#include <boost/asio/ip/tcp.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/steady_timer.hpp>
#include <fmt/format.h>

#include "charger/commit_file.hpp"
#include "charger/connection.hpp"
#include "charger/declaration.hpp"
#include "charger/utc_time.hpp"
#include "config/config_error.hpp"
#include "io/output_dir.hpp"

namespace pevsched::charger {

namespace asio = boost::asio;
using tcp = asio::ip::tcp;

std::string BasicAuthorization(const std::string& id, const std::string& password) {
  static constexpr char kAlphabet[] = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  const std::string in = id + ":" + password;
  std::string out;
  for (size_t i = 0; i < in.size(); i += 3) {
    uint32_t n = static_cast<uint8_t>(in[i]) << 16;
    if (i + 1 < in.size()) n |= static_cast<uint8_t>(in[i + 1]) << 8;
    if (i + 2 < in.size()) n |= static_cast<uint8_t>(in[i + 2]);
    out += kAlphabet[(n >> 18) & 63];
    out += kAlphabet[(n >> 12) & 63];
    out += i + 1 < in.size() ? kAlphabet[(n >> 6) & 63] : '=';
    out += i + 2 < in.size() ? kAlphabet[n & 63] : '=';
  }
  return "Basic " + out;
}

std::string ChooseSubprotocol(const std::string& offered) {
  size_t start = 0;
  while (start <= offered.size()) {
    size_t end = offered.find(',', start);
    if (end == std::string::npos) end = offered.size();
    std::string token = offered.substr(start, end - start);
    token.erase(0, token.find_first_not_of(" \t"));
    token.erase(token.find_last_not_of(" \t") + 1);
    if (ocpp::VersionFromSubprotocol(token)) return token;
    start = end + 1;
  }
  return "";
}

struct Endpoint::Impl : ConnectionHost {
  Impl(asio::io_context& io_context, const OcppConfig& c, EndpointPaths p)
      : io(io_context), config(c), paths(std::move(p)), acceptor(io), poll(io), tls(asio::ssl::context::tls_server),
        state(LoadChargerState(paths.state_dir, c.station, c.charge_point_id)) {
    if (c.security_profile == 2) {
      tls.set_options(asio::ssl::context::default_workarounds | asio::ssl::context::no_sslv2 |
                      asio::ssl::context::no_sslv3 | asio::ssl::context::no_tlsv1 | asio::ssl::context::no_tlsv1_1);
      tls.use_certificate_chain_file(c.tls_cert_file);
      tls.use_private_key_file(c.tls_key_file, asio::ssl::context::pem);
    }
  }

  void Accept() {
    acceptor.async_accept([this](boost::system::error_code ec, tcp::socket socket) {
      if (!ec) {
        if (config.security_profile == 2)
          MakeTlsConnection(std::move(socket), tls, this)->Run();
        else
          MakePlainConnection(std::move(socket), this)->Run();
      }
      Accept();
    });
  }

  // Every 200 ms (a stat each: the poll is most of a commit's latency, docs/benchmarks.md
  // "OCPP commit latency"): a new commit or declaration file, and the counters file.
  void Poll() {
    poll.expires_after(std::chrono::milliseconds(200));
    poll.async_wait([this](boost::system::error_code ec) {
      if (ec) return;
      ReadNewCommit();
      ReadNewDeclaration();
      WriteCounters();
      Poll();
    });
  }

  // A declaration applies to the session open on its connector now, or else to the next one
  // that starts there (Save runs after every message that changes the state).
  void ReadNewDeclaration() {
    std::error_code ec;
    const std::string path = DeclarationPath(paths.state_dir, config.station);
    const auto stamp = std::filesystem::last_write_time(path, ec);
    if (ec || stamp == declaration_stamp) return;
    declaration_stamp = stamp;
    try {
      pending = ReadDeclaration(path);
      Save();
    } catch (const ConfigError& e) {
      ++bad_declarations;
      std::cerr << "pev-charger: ignoring the declaration: " << e.what() << "\n";
    }
  }

  void ReadNewCommit() {
    std::error_code ec;
    if (paths.commit_file.empty()) return;
    const auto stamp = std::filesystem::last_write_time(paths.commit_file, ec);
    if (ec || stamp == commit_stamp) return;
    commit_stamp = stamp;
    try {
      commit = ReadCommit(paths.commit_file);
      if (current) current->Commit(*commit);
    } catch (const ConfigError& e) {
      ++bad_commits;  // the writer's bug: logged and counted, the last good commit stays
      std::cerr << "pev-charger: ignoring the commit file: " << e.what() << "\n";
    }
  }

  void WriteCounters() {
    nlohmann::json j = counters.ToJson();
    j["upgrades_refused"] = refused;
    j["connections"] = connections;
    j["connected"] = current != nullptr;
    j["version"] = current ? std::string(ocpp::ToString(current->Version())) : "";
    j["bad_commits"] = bad_commits;
    j["bad_declarations"] = bad_declarations;
    // Rewritten when a counter changed, and once a minute anyway so that written_utc says the
    // endpoint is alive.
    const std::string counters_text = j.dump();
    const int64_t now = NowUtc();
    if (counters_text == last_counters && now - last_counters_utc < 60) return;
    last_counters = counters_text;
    last_counters_utc = now;
    j["written_utc"] = now;
    const std::string text = j.dump(2) + "\n";
    WriteFileAtomic(CountersPath(paths.state_dir, config.station), text);
  }

  // ConnectionHost
  const OcppConfig& Config() const override { return config; }
  ChargerState& State() override { return state; }
  LinkCounters& Counters() override { return counters; }
  void Save() override {
    if (pending && ApplyDeclaration(*pending, &state)) pending.reset();
    SaveChargerState(paths.state_dir, state);
  }
  void Refused(int status) override { ++refused[std::to_string(status)]; }
  void Attached(ConnectionBase* c) override {
    if (current && current != c) current->Close();  // the charger reconnected: the old socket is dead
    current = c;
    ++connections;
    if (commit) c->Commit(*commit);
  }
  void Detached(ConnectionBase* c) override {
    if (current == c) current = nullptr;
    WriteCounters();
  }

  asio::io_context& io;
  const OcppConfig& config;
  EndpointPaths paths;
  tcp::acceptor acceptor;
  asio::steady_timer poll;
  asio::ssl::context tls;
  ChargerState state;
  LinkCounters counters;
  ConnectionBase* current = nullptr;
  std::optional<Commit> commit;
  std::filesystem::file_time_type commit_stamp{}, declaration_stamp{};
  std::optional<Declaration> pending;
  std::map<std::string, int64_t> refused;
  int64_t connections = 0, bad_commits = 0, bad_declarations = 0;
  std::string last_counters;
  int64_t last_counters_utc = 0;
};

Endpoint::Endpoint(asio::io_context& io, const OcppConfig& config, EndpointPaths paths)
    : impl_(std::make_unique<Impl>(io, config, std::move(paths))) {}
Endpoint::~Endpoint() = default;

void Endpoint::Start() {
  const tcp::endpoint at(asio::ip::make_address(impl_->config.listen_address), static_cast<unsigned short>(impl_->config.port));
  impl_->acceptor.open(at.protocol());
  impl_->acceptor.set_option(asio::socket_base::reuse_address(true));
  impl_->acceptor.bind(at);
  impl_->acceptor.listen();
  impl_->Save();
  impl_->ReadNewCommit();
  impl_->ReadNewDeclaration();
  impl_->WriteCounters();
  impl_->Accept();
  impl_->Poll();
}

void Endpoint::Flush() { impl_->WriteCounters(); }

unsigned short Endpoint::port() const { return impl_->acceptor.local_endpoint().port(); }

}  // namespace pevsched::charger
