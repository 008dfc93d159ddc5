#pragma once
// A counter-based random draw: a pure function of its inputs, so an in-process simulation and
// a fleet of processes draw the same numbers without sharing any generator state.
#include <cstdint>

namespace pevsched {

// SplitMix64's finaliser, a bijective avalanche mix.
constexpr uint64_t Mix64(uint64_t z) {
  z += 0x9e3779b97f4a7c15ULL;
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ULL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebULL;
  return z ^ (z >> 31);
}

constexpr uint64_t HashCounter(uint64_t seed, uint64_t a, uint64_t b, uint64_t c, uint64_t d,
                               uint64_t stream) {
  uint64_t h = Mix64(seed ^ 0x6a09e667f3bcc909ULL);
  h = Mix64(h ^ a);
  h = Mix64(h ^ b);
  h = Mix64(h ^ c);
  h = Mix64(h ^ d);
  return Mix64(h ^ stream);
}

// A counter stream: a prefix (seed, a, b, c) hashed once into a key, then one SplitMix64 round
// per 64-bit draw, Mix64(key + index * golden gamma) — SplitMix64's own output sequence started
// at the key, so draws along a stream are as good as SplitMix64's and distinct indices of one
// key give distinct bits (the map index -> Mix64(key + index * gamma) is a bijection). Separate
// from HashCounter (other IV), whose values the graph, schedule and fleet loss draws rely on.
constexpr uint64_t CounterStreamKey(uint64_t seed, uint64_t a, uint64_t b, uint64_t c) {
  uint64_t h = Mix64(seed ^ 0xbb67ae8584caa73bULL);
  h = Mix64(h ^ a);
  h = Mix64(h ^ b);
  return Mix64(h ^ c);
}

constexpr uint64_t CounterStreamBits(uint64_t key, uint64_t index) {
  return Mix64(key + index * 0x9e3779b97f4a7c15ULL);
}

// Uniform on the open interval (0, 1), 53 random bits.
constexpr double ToOpenUnit(uint64_t bits) {
  return (static_cast<double>(bits >> 11) + 0.5) * (1.0 / 9007199254740992.0);
}

}  // namespace pevsched
