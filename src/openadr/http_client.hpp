#pragma once
// One HTTP/1.1 request over TCP or TLS (Boost.Beast), with a hard deadline: when it passes the
// connection is closed and the request fails, whatever the server does (docs/openadr.md
// "The client"). No retries here; the caller decides.
#include <chrono>
#include <string>
#include <utility>
#include <vector>

namespace pevsched {

struct HttpUrl {
  bool tls = false;
  std::string host, port, path;  // path without a trailing '/', "" for the root
};

// http://host[:port][/path] or https://...; false with *error naming what was expected.
bool ParseHttpUrl(const std::string& text, HttpUrl* out, std::string* error);

struct HttpResponse {
  int status = 0;      // 0: no answer (refused, timed out, TLS failure); see error
  std::string body;
  std::string error;
};

using HttpHeaders = std::vector<std::pair<std::string, std::string>>;

// `target` is appended to url.path ("/events?skip=0"). TLS verifies the server's certificate
// against the system's store and its host name.
HttpResponse HttpRequest(const HttpUrl& url, const std::string& method, const std::string& target,
                         const HttpHeaders& headers, const std::string& body, std::chrono::milliseconds timeout);

// application/x-www-form-urlencoded escaping of one value.
std::string FormEscape(const std::string& value);

}  // namespace pevsched
