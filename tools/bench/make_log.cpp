// spy_make_log: writes a large synthetic fleet log for tools/bench/spy_bench.sh (pev-spy
// throughput). Usage: spy_make_log OUT.lcmlog MEGABYTES
#include <cstdio>
#include <cstdlib>
#include <string>

#include "pev/gradient_t.hpp"
#include "pev/flux_t.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"

int main(int argc, char** argv) {
  if (argc != 3) {
    std::fprintf(stderr, "usage: %s OUT.lcmlog MEGABYTES\n", argv[0]);
    return 2;
  }
  const long long target = std::atoll(argv[2]) * 1000000LL;
  pevsched::LogWriter log(argv[1]);
  if (!log.good()) {
    std::fprintf(stderr, "%s\n", log.error().c_str());
    return 2;
  }
  // A fleet-like mix: 40 stations' gradients and fluxes over 96 slots, 1 ms apart.
  constexpr int kSlots = 96, kStations = 40;
  pev::gradient_t g{};
  g.slots = kSlots;
  g.num_active = g.num_spread = kSlots;
  g.z.assign(kSlots, 0.5);
  g.x.assign(kSlots, 1.5);
  g.spread_hi.assign(kSlots, 1.0);
  g.spread_lo.assign(kSlots, -1.0);
  g.criterion = "none";
  pev::flux_t fl{};
  fl.slots = kSlots;
  fl.num_active = kSlots;
  fl.num_edges = 2;
  fl.peer = {1, 2};
  fl.cumulative.assign(2, std::vector<double>(kSlots, 0.25));
  fl.last = fl.cumulative;
  long long written = 0;
  int64_t t = 1'700'000'000'000'000;
  for (int64_t i = 0; written < target; ++i) {
    const int station = static_cast<int>(i % kStations);
    g.header.sender_id = fl.header.sender_id = station;
    g.header.iteration = fl.header.iteration = static_cast<int32_t>(i / kStations);
    const bool flux = (i / kStations) % 2 == 1;
    const auto buf = flux ? pevsched::Encode(fl) : pevsched::Encode(g);
    const std::string channel = (flux ? "FLUX_" : "GRADIENT_") + std::to_string(station);
    if (!log.Write(channel, t, buf.data(), buf.size())) {
      std::fprintf(stderr, "%s\n", log.error().c_str());
      return 1;
    }
    written += static_cast<long long>(buf.size() + channel.size() + 20);
    t += 1000;
  }
  return log.Close() ? 0 : 1;
}
