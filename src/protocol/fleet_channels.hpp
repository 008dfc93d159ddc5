#pragma once
// Channel names of one fleet: PREFIX + HORIZON, PROBLEM, GRADIENT, FLUX, ALLOCATION, PLAN,
// BENCHMARK. The prefix comes from config (default "PEV_").
#include <string>

namespace pevsched {

struct FleetChannels {
  std::string horizon, problem, gradient, flux, allocation, plan, benchmark;

  explicit FleetChannels(const std::string& prefix = "PEV_")
      : horizon(prefix + "HORIZON"),
        problem(prefix + "PROBLEM"),
        gradient(prefix + "GRADIENT"),
        flux(prefix + "FLUX"),
        allocation(prefix + "ALLOCATION"),
        plan(prefix + "PLAN"),
        benchmark(prefix + "BENCHMARK") {}
};

// Sender ids: stations 0..n-1, the grid agent n, the benchmark kBenchmarkSender.
constexpr int kBenchmarkSender = -2;

}  // namespace pevsched
