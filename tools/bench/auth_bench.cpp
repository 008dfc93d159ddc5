// What authentication costs one message (docs/security.md "Security"): sealing as a station
// does (one tag per receiver, for 8 and 41 receivers) and a receiver's tag check, against the
// alternative of per-station Ed25519 signatures (one signature, checked by every receiver),
// which the grid uses for its announcements and commits. Prints figures; not a test.
#include <benchmark/benchmark.h>

#include <cstdint>
#include <utility>
#include <vector>

#include "transport/auth_envelope.hpp"
#include "transport/fleet_key.hpp"

namespace {

using namespace pevsched;

const std::vector<PartyKeys>& Keys() {
  static const std::vector<PartyKeys> keys = DealFleetKeys(40, 1);
  return keys;
}

std::vector<std::pair<int32_t, const PairKey*>> Receivers(int count) {
  std::vector<std::pair<int32_t, const PairKey*>> to;
  for (int32_t p = 0; p <= 40 && static_cast<int>(to.size()) < count; ++p)
    if (const PairKey* k = Keys()[3].With(p)) to.emplace_back(p, k);
  return to;
}

// A lean gradient of the default horizon is a few hundred bytes; a plan is ~30 kB.
void BM_SealTags(benchmark::State& state) {
  std::vector<uint8_t> payload(static_cast<size_t>(state.range(0)), 0x5a);
  const auto to = Receivers(static_cast<int>(state.range(1)));
  TrailerFields f;
  f.sender = 3;
  for (auto _ : state) {
    ++f.seq;
    benchmark::DoNotOptimize(SealMacs("PEV_GRADIENT", payload.data(), payload.size(), f, to));
  }
}
BENCHMARK(BM_SealTags)->Args({256, 8})->Args({256, 40})->Args({1024, 8});

void BM_CheckTag(benchmark::State& state) {
  std::vector<uint8_t> payload(static_cast<size_t>(state.range(0)), 0x5a);
  TrailerFields f;
  f.sender = 3;
  const std::vector<uint8_t> sealed = SealMacs("PEV_GRADIENT", payload.data(), payload.size(), f, Receivers(8));
  const PairKey& key = *Keys()[7].With(3);
  for (auto _ : state) {
    SealedView v;
    benchmark::DoNotOptimize(SplitSealed(sealed.data(), sealed.size(), &v) &&
                             CheckTag("PEV_GRADIENT", v, 7, key) == TagCheck::kValid);
  }
}
BENCHMARK(BM_CheckTag)->Arg(256)->Arg(1024);

void BM_SignEd25519(benchmark::State& state) {
  std::vector<uint8_t> payload(static_cast<size_t>(state.range(0)), 0x5a);
  TrailerFields f;
  f.sender = 40;
  for (auto _ : state) {
    ++f.seq;
    benchmark::DoNotOptimize(SealSigned("PEV_PLAN", payload.data(), payload.size(), f, {}, *Keys()[40].grid_secret));
  }
}
BENCHMARK(BM_SignEd25519)->Arg(256)->Arg(32768);

void BM_VerifyEd25519(benchmark::State& state) {
  std::vector<uint8_t> payload(static_cast<size_t>(state.range(0)), 0x5a);
  TrailerFields f;
  f.sender = 40;
  const std::vector<uint8_t> sealed = SealSigned("PEV_PLAN", payload.data(), payload.size(), f, {}, *Keys()[40].grid_secret);
  for (auto _ : state) {
    SealedView v;
    benchmark::DoNotOptimize(SplitSealed(sealed.data(), sealed.size(), &v) &&
                             SignatureValid("PEV_PLAN", v, Keys()[0].grid_public));
  }
}
BENCHMARK(BM_VerifyEd25519)->Arg(256)->Arg(32768);

}  // namespace

BENCHMARK_MAIN();
