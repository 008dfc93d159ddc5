// publish_flood: publishes --count gradient_t messages (consecutive header.seq from 0) as fast
// as possible or at --rate msgs/s, for tools/bench/logger_bench.sh. 96 slots and no echoes
// make each message about 3 KB, a large fleet gradient.
#include <chrono>
#include <cstdio>
#include <string>
#include <thread>

#include <CLI/CLI.hpp>

#include "protocol/codec.hpp"
#include "transport/lcm_bus.hpp"

int main(int argc, char** argv) {
  CLI::App app{"publish_flood: flood an LCM bus with gradient_t messages"};
  std::string url, channel = "FLOOD_GRADIENT";
  int64_t count = 10000;
  int slots = 96, sender = 0;
  double rate = 0;
  app.add_option("--lcm-url", url, "LCM URL");
  app.add_option("--channel", channel)->capture_default_str();
  app.add_option("--count", count)->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--slots", slots, "slots per message (8*4 bytes each)")
      ->check(CLI::PositiveNumber)->capture_default_str();
  app.add_option("--rate", rate, "messages per second (0: as fast as possible)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--sender", sender)->capture_default_str();
  CLI11_PARSE(app, argc, argv);

  pevsched::LcmBus bus(url);
  if (!bus.good()) {
    std::fprintf(stderr, "publish_flood: cannot open LCM '%s'\n", bus.url().c_str());
    return 1;
  }
  pev::gradient_t m{};
  m.header.fleet_id = 1;
  m.header.sender_id = sender;
  m.slots = slots;
  m.num_active = m.num_spread = slots;
  m.z.assign(static_cast<size_t>(slots), 0.5);
  m.x.assign(static_cast<size_t>(slots), 1.5);
  m.spread_hi.assign(static_cast<size_t>(slots), 2.5);
  m.spread_lo.assign(static_cast<size_t>(slots), -2.5);
  m.criterion = "";
  m.num_echoes = 0;
  size_t bytes = 0;
  const auto start = std::chrono::steady_clock::now();
  for (int64_t i = 0; i < count; ++i) {
    if (rate > 0)
      std::this_thread::sleep_until(start + std::chrono::duration<double>(i / rate));
    m.header.seq = i;
    m.header.iteration = static_cast<int32_t>(i);
    const auto buf = pevsched::Encode(m);
    if (buf.empty() || !bus.Publish(channel, buf.data(), buf.size())) {
      std::fprintf(stderr, "publish_flood: publish %ld failed\n", i);
      return 1;
    }
    bytes = buf.size();
  }
  const double s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  std::printf("publish_flood: %ld messages of %zu bytes in %.3f s (%.0f msg/s, %.1f MB/s)\n",
              count, bytes, s, count / s, count * bytes / s / 1e6);
  return 0;
}
