#pragma once
// An OpenADR 3 VEN's side of a VTN (docs/openadr.md "The signal path"): an OAuth2 client-credentials
// bearer token, the configured program's events with paging, and reports. Every call of a poll
// shares one deadline, so a VTN that is down or slow costs at most the timeout.
#include <chrono>
#include <string>

#include <nlohmann/json.hpp>

#include "openadr/http_client.hpp"

namespace pevsched {

struct VtnOptions {
  std::string url;            // the VTN's base URL
  std::string token_url;      // empty: url + "/auth/token"
  std::string program;        // programName, as the operator named it
  std::string client_id, client_secret;
  int timeout_ms = 2000;      // one poll's budget (token, program, every page)
  int page_limit = 50;        // the VTN's largest page (openleadr-vtn: 50)
};

class VtnClient {
 public:
  // Throws std::invalid_argument on a bad URL.
  explicit VtnClient(VtnOptions options);

  // Every event of the program (paged: skip += limit until a short page). False with *error
  // saying what failed (no answer, HTTP status and body, bad JSON, no such program).
  bool FetchEvents(nlohmann::json* events, std::string* error);
  // POST /reports; false with *error.
  bool PostReport(const nlohmann::json& report, std::string* error);

  const std::string& program_id() const { return program_id_; }

 private:
  using Deadline = std::chrono::steady_clock::time_point;
  bool Token(Deadline deadline, std::string* error);
  // A GET or POST with the bearer token; a 401 fetches a new token and retries once.
  HttpResponse Call(const std::string& method, const std::string& target, const std::string& body, Deadline deadline);
  bool GetAll(const std::string& what, const std::string& query, Deadline deadline, nlohmann::json* out,
              std::string* error);
  bool ResolveProgram(Deadline deadline, std::string* error);

  VtnOptions options_;
  HttpUrl url_, token_url_;
  std::string token_, program_id_;
};

}  // namespace pevsched
