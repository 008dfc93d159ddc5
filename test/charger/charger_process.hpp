// pev-charger as a real process against the Python charge points (tools/ocpp/charge_point_sim.py):
// scratch directory, config, password, certificates, the endpoint started and stopped, the
// simulator run to its end and its JSON log read back.
#pragma once

#include <netinet/in.h>
#include <signal.h>
#include <sys/socket.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <string>
#include <thread>

#include <nlohmann/json.hpp>

#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/scratch.hpp"

namespace pevsched::testing {

inline constexpr const char* kPassword = "sixteen-chars-pw-123";

class ChargerRun {
 public:
  ChargerRun(const std::string& name, int port) : port_(port) {
    dir_ = Scratch("charger_" + name);
    std::filesystem::create_directories(dir_ / "state");
    std::ofstream(dir_ / "pw") << kPassword << "\n";
  }
  ~ChargerRun() {
    Stop();
    std::filesystem::remove_all(dir_);
  }
  std::filesystem::path dir() const { return dir_; }
  std::filesystem::path state() const { return dir_ / "state"; }

  // The ocpp: section with the test's own lines appended (YAML, two-space indented keys).
  void WriteConfig(const std::string& extra) {
    std::ofstream(dir_ / "charger.yaml") << "ocpp:\n  port: " << port_ << "\n  charge_point_id: CP1\n"
                                         << "  password_file: pw\n  safe_share_kw: 3.7\n" << extra;
  }

  // A CA, and a server certificate for 127.0.0.1 signed by it (openssl CLI).
  void MakeCertificates() {
    const std::string d = dir_.string();
    const std::string cmd =
        "cd " + d + " && openssl req -x509 -newkey rsa:2048 -nodes -keyout ca.key -out ca.pem -days 2 "
        "-subj /CN=pevsched-test-ca >/dev/null 2>&1 && openssl req -newkey rsa:2048 -nodes -keyout server.key "
        "-out server.csr -subj /CN=127.0.0.1 >/dev/null 2>&1 && printf 'subjectAltName=IP:127.0.0.1\\n' > san.ext && "
        "openssl x509 -req -in server.csr -CA ca.pem -CAkey ca.key -CAcreateserial -out server.pem -days 2 "
        "-extfile san.ext >/dev/null 2>&1";
    if (std::system(cmd.c_str()) != 0) throw std::runtime_error("openssl could not make the test certificates");
  }

  // Starts pev-charger and waits until its port accepts (or it exits).
  bool Start(const std::string& args = "") {
    pid_ = StartShell("exec " + BinDir() + "/pev-charger --config " + (dir_ / "charger.yaml").string() +
                      " --state-dir " + state().string() + " " + args + " 2>>" + (dir_ / "charger.log").string());
    for (int i = 0; i < 600; ++i) {  // a readiness wait, not a timed assertion
      int status = 0;
      if (::waitpid(pid_, &status, WNOHANG) == pid_) {
        pid_ = -1;
        return false;
      }
      if (Accepts()) return true;
      std::this_thread::sleep_for(std::chrono::milliseconds(50));
    }
    return false;
  }

  void Stop(int signal = SIGTERM) {
    if (pid_ <= 0) return;
    ::kill(pid_, signal);
    int status = 0;
    ::waitpid(pid_, &status, 0);
    pid_ = -1;
  }

  // Runs the simulator on `spec` (its "url" filled in) and returns its log.
  // With tls and !trust_ca the client checks the server against the system's CAs only.
  nlohmann::json Simulate(nlohmann::json spec, bool tls = false, bool trust_ca = true) {
    spec["url"] = std::string(tls ? "wss" : "ws") + "://127.0.0.1:" + std::to_string(port_);
    if (tls && trust_ca) spec["ca"] = (dir_ / "ca.pem").string();
    std::ofstream(dir_ / "spec.json") << spec.dump();
    const std::string cmd = SourceDir() + "/.venv/bin/python " + SourceDir() + "/tools/ocpp/charge_point_sim.py --spec " +
                            (dir_ / "spec.json").string() + " --log " + (dir_ / "sim.json").string() + " 2>>" +
                            (dir_ / "sim.log").string();
    if (std::system(cmd.c_str()) != 0) return nullptr;
    return nlohmann::json::parse(std::ifstream(dir_ / "sim.json"));
  }

  // pev-declare with `args` for station 0; its exit code.
  int Declare(const std::string& args) const {
    const std::string cmd = BinDir() + "/pev-declare --state-dir " + state().string() + " " + args + " 2>>" +
                            (dir_ / "declare.log").string();
    const int status = std::system(cmd.c_str());
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
  }

  nlohmann::json StateFile() const { return nlohmann::json::parse(std::ifstream(state() / "charger_0.json")); }
  nlohmann::json Counters() const {
    return nlohmann::json::parse(std::ifstream(state() / "charger_0.counters.json"));
  }

 private:
  bool Accepts() const {
    const int s = ::socket(AF_INET, SOCK_STREAM, 0);
    sockaddr_in a{};
    a.sin_family = AF_INET;
    a.sin_port = htons(static_cast<uint16_t>(port_));
    a.sin_addr.s_addr = htonl(INADDR_LOOPBACK);
    const bool ok = ::connect(s, reinterpret_cast<sockaddr*>(&a), sizeof a) == 0;
    ::close(s);
    return ok;
  }

  int port_;
  pid_t pid_ = -1;
  std::filesystem::path dir_;
};

// The events of kind `dir` in one charge point's log.
inline std::vector<nlohmann::json> Events(const nlohmann::json& cp, const std::string& dir) {
  std::vector<nlohmann::json> out;
  for (const auto& e : cp.at("events"))
    if (e.at("dir") == dir) out.push_back(e);
  return out;
}

}  // namespace pevsched::testing
