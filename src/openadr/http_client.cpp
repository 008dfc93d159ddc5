#include "openadr/http_client.hpp"

#include <cctype>

#include <boost/asio/co_spawn.hpp>
#include <boost/asio/detached.hpp>
#include <boost/asio/ssl.hpp>
#include <boost/asio/use_awaitable.hpp>
#include <boost/beast/core.hpp>
#include <boost/beast/http.hpp>
#include <boost/beast/ssl.hpp>
#include <boost/beast/version.hpp>
#include <fmt/format.h>

namespace pevsched {
namespace {

namespace asio = boost::asio;
namespace beast = boost::beast;
namespace http = beast::http;
using asio::use_awaitable;

// Sends `req` on a connected stream (plain or TLS) and reads the answer into *out.
template <typename Stream>
asio::awaitable<void> Exchange(Stream& stream, http::request<http::string_body>& req, HttpResponse* out) {
  co_await http::async_write(stream, req, use_awaitable);
  beast::flat_buffer buffer;
  http::response_parser<http::string_body> parser;
  parser.body_limit(64 * 1024 * 1024);  // a page of events is a few kB; this only bounds a bad server
  co_await http::async_read(stream, buffer, parser, use_awaitable);
  out->status = static_cast<int>(parser.get().result_int());
  out->body = std::move(parser.get().body());
}

// The client's TLS context, made on the first https request and kept: loading the system's trust
// store is about 10 ms of CPU, and a poll makes three requests or more (docs/benchmarks.md
// "OpenADR 3 signals" measured it when every request, http too, made its own).
asio::ssl::context& TlsContext() {
  static asio::ssl::context* const tls = [] {
    auto* c = new asio::ssl::context(asio::ssl::context::tls_client);  // never freed: one per process
    c->set_default_verify_paths();
    c->set_verify_mode(asio::ssl::verify_peer);
    return c;
  }();
  return *tls;
}

asio::awaitable<void> Run(const HttpUrl& url, http::request<http::string_body>& req, HttpResponse* out,
                          std::chrono::steady_clock::time_point deadline) {
  auto executor = co_await asio::this_coro::executor;
  asio::ip::tcp::resolver resolver(executor);
  const auto endpoints = co_await resolver.async_resolve(url.host, url.port, use_awaitable);
  if (!url.tls) {
    beast::tcp_stream stream(executor);
    stream.expires_at(deadline);
    co_await stream.async_connect(endpoints, use_awaitable);
    co_await Exchange(stream, req, out);
    beast::error_code ignored;
    stream.socket().shutdown(asio::ip::tcp::socket::shutdown_both, ignored);
    co_return;
  }
  beast::ssl_stream<beast::tcp_stream> stream(executor, TlsContext());
  if (!SSL_set_tlsext_host_name(stream.native_handle(), url.host.c_str()))
    throw std::runtime_error("TLS: cannot set the server name " + url.host);
  stream.set_verify_callback(asio::ssl::host_name_verification(url.host));
  beast::get_lowest_layer(stream).expires_at(deadline);
  co_await beast::get_lowest_layer(stream).async_connect(endpoints, use_awaitable);
  co_await stream.async_handshake(asio::ssl::stream_base::client, use_awaitable);
  co_await Exchange(stream, req, out);
}

}  // namespace

bool ParseHttpUrl(const std::string& text, HttpUrl* out, std::string* error) {
  HttpUrl u;
  std::string rest;
  if (text.rfind("http://", 0) == 0) rest = text.substr(7);
  else if (text.rfind("https://", 0) == 0) u.tls = true, rest = text.substr(8);
  else return (*error = "expected a URL http://host[:port][/path] or https://..., got '" + text + "'"), false;
  const size_t slash = rest.find('/');
  std::string authority = rest.substr(0, slash);
  u.path = slash == std::string::npos ? "" : rest.substr(slash);
  while (!u.path.empty() && u.path.back() == '/') u.path.pop_back();
  const size_t colon = authority.rfind(':');
  u.host = authority.substr(0, colon);
  u.port = colon == std::string::npos ? (u.tls ? "443" : "80") : authority.substr(colon + 1);
  const bool port_ok = !u.port.empty() && u.port.size() <= 5 &&
                       u.port.find_first_not_of("0123456789") == std::string::npos && std::stoi(u.port) <= 65535;
  if (u.host.empty() || !port_ok || u.path.find_first_of("?# ") != std::string::npos)
    return (*error = "expected a URL http://host[:port][/path] or https://..., got '" + text + "'"), false;
  *out = u;
  return true;
}

HttpResponse HttpRequest(const HttpUrl& url, const std::string& method, const std::string& target,
                         const HttpHeaders& headers, const std::string& body, std::chrono::milliseconds timeout) {
  HttpResponse out;
  http::request<http::string_body> req{http::string_to_verb(method), url.path + target, 11};
  req.set(http::field::host, url.host);
  req.set(http::field::user_agent, "pevsched pev-signals");
  for (const auto& [name, value] : headers) req.set(name, value);
  if (!body.empty() || method == "POST") {
    req.body() = body;
    req.prepare_payload();
  }
  asio::io_context io;
  const auto deadline = std::chrono::steady_clock::now() + timeout;
  bool done = false;
  asio::co_spawn(io, Run(url, req, &out, deadline), [&](std::exception_ptr e) {
    done = true;
    if (!e) return;
    try {
      std::rethrow_exception(e);
    } catch (const std::exception& ex) {
      out.status = 0;
      out.error = ex.what();
    }
  });
  // The hard deadline: the resolver is not covered by the stream's expiry, run_until is.
  io.run_until(deadline + std::chrono::milliseconds(50));
  if (!done) {
    out.status = 0;
    out.error = fmt::format("no answer within {} ms", timeout.count());
  }
  return out;
}

std::string FormEscape(const std::string& value) {
  std::string out;
  for (unsigned char c : value) {
    if (std::isalnum(c) || c == '-' || c == '_' || c == '.' || c == '~') out += static_cast<char>(c);
    else out += fmt::format("%{:02X}", c);
  }
  return out;
}

}  // namespace pevsched
