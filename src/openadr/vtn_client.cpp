#include "openadr/vtn_client.hpp"

#include <algorithm>
#include <stdexcept>

#include <fmt/format.h>

namespace pevsched {
namespace {

std::chrono::milliseconds Left(std::chrono::steady_clock::time_point deadline) {
  return std::max(std::chrono::duration_cast<std::chrono::milliseconds>(deadline - std::chrono::steady_clock::now()),
                  std::chrono::milliseconds(1));
}

std::string Describe(const std::string& what, const HttpResponse& r) {
  if (r.status == 0) return what + ": " + r.error;
  return fmt::format("{}: HTTP {} {}", what, r.status, r.body.substr(0, 300));
}

}  // namespace

VtnClient::VtnClient(VtnOptions options) : options_(std::move(options)) {
  std::string error;
  if (!ParseHttpUrl(options_.url, &url_, &error)) throw std::invalid_argument("openadr.url: " + error);
  const std::string token = options_.token_url.empty() ? options_.url + "/auth/token" : options_.token_url;
  if (!ParseHttpUrl(token, &token_url_, &error)) throw std::invalid_argument("openadr.token_url: " + error);
}

bool VtnClient::Token(Deadline deadline, std::string* error) {
  const std::string form = "grant_type=client_credentials&client_id=" + FormEscape(options_.client_id) +
                           "&client_secret=" + FormEscape(options_.client_secret);
  const HttpResponse r = HttpRequest(token_url_, "POST", "", {{"Content-Type", "application/x-www-form-urlencoded"}},
                                     form, Left(deadline));
  if (r.status != 200) return (*error = Describe("OAuth token", r)), false;
  const nlohmann::json j = nlohmann::json::parse(r.body, nullptr, false);
  if (!j.is_object() || !j.contains("access_token") || !j["access_token"].is_string())
    return (*error = "OAuth token: the answer has no access_token"), false;
  token_ = j["access_token"].get<std::string>();
  return true;
}

HttpResponse VtnClient::Call(const std::string& method, const std::string& target, const std::string& body,
                             Deadline deadline) {
  HttpResponse r;
  for (int attempt = 0; attempt < 2; ++attempt) {
    if (token_.empty() && !Token(deadline, &r.error)) return r;
    HttpHeaders headers = {{"Authorization", "Bearer " + token_}, {"Accept", "application/json"}};
    if (!body.empty()) headers.push_back({"Content-Type", "application/json"});
    r = HttpRequest(url_, method, target, headers, body, Left(deadline));
    if (r.status != 401) return r;
    token_.clear();  // expired or revoked: one fresh token, then give up
  }
  return r;
}

bool VtnClient::GetAll(const std::string& what, const std::string& query, Deadline deadline, nlohmann::json* out,
                       std::string* error) {
  *out = nlohmann::json::array();
  for (int skip = 0;; skip += options_.page_limit) {
    const std::string target = fmt::format("/{}?{}skip={}&limit={}", what, query, skip, options_.page_limit);
    const HttpResponse r = Call("GET", target, "", deadline);
    if (r.status != 200) return (*error = Describe("GET " + target, r)), false;
    const nlohmann::json page = nlohmann::json::parse(r.body, nullptr, false);
    if (!page.is_array()) return (*error = "GET " + target + ": expected a JSON array"), false;
    for (const auto& item : page) out->push_back(item);
    if (static_cast<int>(page.size()) < options_.page_limit) return true;
  }
}

bool VtnClient::ResolveProgram(Deadline deadline, std::string* error) {
  if (!program_id_.empty()) return true;
  nlohmann::json programs;
  if (!GetAll("programs", "", deadline, &programs, error)) return false;
  for (const auto& p : programs)
    if (p.is_object() && p.value("programName", std::string()) == options_.program && p.contains("id") &&
        p["id"].is_string()) {
      program_id_ = p["id"].get<std::string>();
      return true;
    }
  return (*error = fmt::format("the VTN has no program named '{}' ({} programs listed)", options_.program,
                               programs.size())),
         false;
}

bool VtnClient::FetchEvents(nlohmann::json* events, std::string* error) {
  const Deadline deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(options_.timeout_ms);
  if (!ResolveProgram(deadline, error)) return false;
  return GetAll("events", "programID=" + FormEscape(program_id_) + "&", deadline, events, error);
}

bool VtnClient::PostReport(const nlohmann::json& report, std::string* error) {
  const Deadline deadline = std::chrono::steady_clock::now() + std::chrono::milliseconds(options_.timeout_ms);
  const HttpResponse r = Call("POST", "/reports", report.dump(), deadline);
  if (r.status != 200 && r.status != 201) return (*error = Describe("POST /reports", r)), false;
  return true;
}

}  // namespace pevsched
