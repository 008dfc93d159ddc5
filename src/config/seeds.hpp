#pragma once
// Where every default seed comes from: each concern draws from its own stream of the config's
// master seed, so changing one draw (say, the graph) leaves the others (the noise) alone, and
// pev-sim and the fleet, reading the same config, derive the same seeds.
#include <cstdint>

#include "core/noise/counter_rng.hpp"

namespace pevsched {

// The salts are part of the reproducibility contract: never renumber them.
enum class SeedStream : uint64_t {
  kInstance = 1,  // pev-sim's quadratic_box instance
  kGraph = 2,
  kSchedule = 3,  // derived from the graph's seed, not the master
  kNoise = 4,
  kSampling = 5,  // the fleet's session sampler
};

constexpr uint64_t SubSeed(uint64_t seed, SeedStream stream) {
  return Mix64(seed ^ (static_cast<uint64_t>(stream) * 0x9e3779b97f4a7c15ULL));
}

// The default of a `seed:` key: 63 bits, because YAML integers are signed.
constexpr uint64_t DefaultSeed(uint64_t master, SeedStream stream) { return SubSeed(master, stream) >> 1; }

// The edge schedule's seed follows the graph's, so a given graph always switches the same way.
constexpr uint64_t ScheduleSeed(uint64_t graph_seed) { return SubSeed(graph_seed, SeedStream::kSchedule); }

// Per MPC horizon k: the noise differs from one horizon to the next, reproducibly; the horizon's
// own seed (announced in horizon_t) likewise.
constexpr uint64_t HorizonNoiseSeed(uint64_t noise_seed, int64_t k) {
  return Mix64(noise_seed ^ Mix64(static_cast<uint64_t>(k)));
}
constexpr uint64_t HorizonSeed(uint64_t master, int64_t k) {
  return Mix64(master ^ Mix64(static_cast<uint64_t>(k) + 0x5EEDULL));
}

}  // namespace pevsched
