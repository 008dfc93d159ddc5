// Message codec: memq round trip of every type, decoding garbage, shapes.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <map>
#include <random>
#include <string>
#include <vector>

#include "transport/messages.hpp"
#include "protocol/codec.hpp"
#include "transport/lcm_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
using Bytes = std::vector<uint8_t>;

void ExpectSame(const pev::header_t& a, const pev::header_t& b) {
  EXPECT_EQ(a.fleet_id, b.fleet_id);
  EXPECT_EQ(a.horizon_id, b.horizon_id);
  EXPECT_EQ(a.sender_id, b.sender_id);
  EXPECT_EQ(a.iteration, b.iteration);
  EXPECT_EQ(a.seq, b.seq);
}
void ExpectSame(const pev::horizon_t& a, const pev::horizon_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.available_kw, b.available_kw);
  EXPECT_EQ(a.seed, b.seed);
  EXPECT_EQ(a.stations, b.stations);
  EXPECT_EQ(a.config_hash, b.config_hash);
  EXPECT_EQ(a.start, b.start);
  EXPECT_EQ(a.present, b.present);
}
void ExpectSame(const pev::agent_problem_t& a, const pev::agent_problem_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.family, b.family);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.a, b.a);
  EXPECT_EQ(a.active, b.active);
  EXPECT_EQ(a.x0, b.x0);
  EXPECT_EQ(a.price_per_kwh, b.price_per_kwh);
  EXPECT_EQ(a.slot_h, b.slot_h);
  EXPECT_EQ(a.gamma, b.gamma);
  EXPECT_EQ(a.target_energy_kwh, b.target_energy_kwh);
  EXPECT_EQ(a.target_from_slot, b.target_from_slot);
  EXPECT_EQ(a.target_to_slot, b.target_to_slot);
  EXPECT_EQ(a.target_value_per_kwh, b.target_value_per_kwh);
  EXPECT_EQ(a.eta, b.eta);
  EXPECT_EQ(a.energy_weight, b.energy_weight);
  EXPECT_EQ(a.target_p_max_kw, b.target_p_max_kw);
  EXPECT_EQ(a.penalty_kind, b.penalty_kind);
  EXPECT_EQ(a.penalty_weight, b.penalty_weight);
  EXPECT_EQ(a.grid_mode, b.grid_mode);
  EXPECT_EQ(a.grid_quadratic, b.grid_quadratic);
  EXPECT_EQ(a.grid_sigma, b.grid_sigma);
}
void ExpectSame(const pev::gradient_t& a, const pev::gradient_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.z, b.z);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.spread_hi, b.spread_hi);
  EXPECT_EQ(a.spread_lo, b.spread_lo);
  EXPECT_EQ(a.finished, b.finished);
  EXPECT_EQ(a.criterion, b.criterion);
  EXPECT_EQ(a.num_echoes, b.num_echoes);
  EXPECT_EQ(a.echo_owner, b.echo_owner);
  EXPECT_EQ(a.echo_applied, b.echo_applied);
}
void ExpectSame(const pev::flux_t& a, const pev::flux_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.num_edges, b.num_edges);
  EXPECT_EQ(a.peer, b.peer);
  EXPECT_EQ(a.cumulative, b.cumulative);
  EXPECT_EQ(a.last, b.last);
}
void ExpectSame(const pev::allocation_t& a, const pev::allocation_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.f, b.f);
  EXPECT_EQ(a.iterations, b.iterations);
  EXPECT_EQ(a.termination, b.termination);
  EXPECT_EQ(a.num_edges, b.num_edges);
  EXPECT_EQ(a.peer, b.peer);
  EXPECT_EQ(a.owner, b.owner);
  EXPECT_EQ(a.applied, b.applied);
}
void ExpectSame(const pev::plan_t& a, const pev::plan_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.stations, b.stations);
  EXPECT_EQ(a.x, b.x);
  EXPECT_EQ(a.s, b.s);
  EXPECT_EQ(a.balance_error_rel, b.balance_error_rel);
  EXPECT_EQ(a.committed, b.committed);
  EXPECT_EQ(a.reason, b.reason);
}
void ExpectSame(const pev::benchmark_t& a, const pev::benchmark_t& b) {
  ExpectSame(a.header, b.header);
  EXPECT_EQ(a.slots, b.slots);
  EXPECT_EQ(a.agents, b.agents);
  EXPECT_EQ(a.f_star, b.f_star);
  EXPECT_EQ(a.x_star, b.x_star);
  EXPECT_EQ(a.lambda_star, b.lambda_star);
  EXPECT_EQ(a.status, b.status);
  EXPECT_EQ(a.solve_s, b.solve_s);
}

// Decodes what arrived on channel and compares field by field, and byte for byte after
// re-encoding (which also covers any field added to the .lcm file after this test).
template <class T>
void CheckArrived(const std::map<std::string, Bytes>& got, const std::string& channel,
                  const T& sent) {
  SCOPED_TRACE(channel);
  ASSERT_EQ(got.count(channel), 1u);
  T decoded{};
  const Bytes& raw = got.at(channel);
  ASSERT_TRUE(Decode(raw.data(), raw.size(), &decoded));
  ExpectSame(sent, decoded);
  EXPECT_EQ(Encode(decoded), Encode(sent));
  EXPECT_EQ(raw, Encode(sent));
}

TEST(Codec, MemqRoundTripOfEveryMessageType) {
  LcmBus bus("memq://");
  ASSERT_TRUE(bus.good());
  std::map<std::string, Bytes> got;
  bus.Subscribe("PEV_.*", [&](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    got[m.channel] = Bytes(p, p + m.size);
    EXPECT_GT(m.receive_utime, 0);
  });
  ASSERT_TRUE(PublishMessage(bus, "PEV_HORIZON", MakeHorizon()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_PROBLEM", MakeAgentProblem()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_GRADIENT", MakeGradient()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_FLUX", MakeFlux()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_ALLOCATION", MakeAllocation()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_PLAN", MakePlan()));
  ASSERT_TRUE(PublishMessage(bus, "PEV_BENCHMARK", MakeBenchmark()));
  EXPECT_EQ(bus.Handle(100), 7);
  CheckArrived(got, "PEV_HORIZON", MakeHorizon());
  CheckArrived(got, "PEV_PROBLEM", MakeAgentProblem());
  CheckArrived(got, "PEV_GRADIENT", MakeGradient());
  CheckArrived(got, "PEV_FLUX", MakeFlux());
  CheckArrived(got, "PEV_ALLOCATION", MakeAllocation());
  CheckArrived(got, "PEV_PLAN", MakePlan());
  CheckArrived(got, "PEV_BENCHMARK", MakeBenchmark());
  EXPECT_EQ(bus.Handle(0), 0);
}

TEST(Codec, EmptyArraysRoundTrip) {
  pev::gradient_t m = MakeGradient();
  m.slots = 0;
  m.num_active = m.num_spread = 0;
  m.z = m.x = m.spread_hi = m.spread_lo = {};
  m.num_echoes = 0;
  m.echo_owner = {};
  m.echo_applied = {};
  m.criterion = "";
  const Bytes raw = Encode(m);
  ASSERT_FALSE(raw.empty());
  pev::gradient_t back{};
  ASSERT_TRUE(Decode(raw.data(), raw.size(), &back));
  ExpectSame(m, back);
}

// Every way a buffer can be wrong: none may throw, all must return false.
TEST(Codec, DecodeOfBadBytesReturnsFalse) {
  pev::gradient_t out{};
  EXPECT_FALSE(Decode(nullptr, 0, &out));
  std::mt19937 rng(3);
  for (size_t len : {0, 1, 7, 8, 9, 40, 41, 200, 4096}) {
    for (int trial = 0; trial < 20; ++trial) {
      Bytes junk(len);
      for (auto& b : junk) b = static_cast<uint8_t>(rng());
      EXPECT_FALSE(Decode(junk.data(), junk.size(), &out)) << len;
    }
  }
  const Bytes good = Encode(MakeGradient());
  // Right fingerprint, everything after it garbage.
  for (int trial = 0; trial < 200; ++trial) {
    Bytes b = good;
    for (size_t i = 8; i < b.size(); ++i) b[i] = static_cast<uint8_t>(rng());
    EXPECT_NO_THROW(Decode(b.data(), b.size(), &out));
  }
  // Every truncation, and one trailing byte too many.
  for (size_t len = 0; len < good.size(); ++len)
    EXPECT_FALSE(Decode(good.data(), len, &out)) << "truncated to " << len;
  Bytes longer = good;
  longer.push_back(0);
  EXPECT_FALSE(Decode(longer.data(), longer.size(), &out));
  // Another type's bytes.
  const Bytes flux = Encode(MakeFlux());
  EXPECT_FALSE(Decode(flux.data(), flux.size(), &out));
  // A negative length field (num_active follows fingerprint, header and slots: byte 44).
  Bytes negative = good;
  for (int i = 0; i < 4; ++i) negative[44 + i] = 0xff;
  EXPECT_FALSE(Decode(negative.data(), negative.size(), &out));
  // A zero-length string (LCM strings carry their NUL, so 0 is malformed).
  pev::gradient_t g = MakeGradient();
  const size_t criterion_len_at = good.size() - g.criterion.size() - 1 - 4 - 4 -
                                  4 * g.echo_owner.size() -
                                  8 * static_cast<size_t>(g.num_echoes * g.num_active);
  Bytes empty_string = good;
  for (int i = 0; i < 4; ++i) empty_string[criterion_len_at + i] = 0;
  EXPECT_FALSE(Decode(empty_string.data(), empty_string.size(), &out));
  // Sanity of the offset arithmetic above: the original decodes.
  EXPECT_TRUE(Decode(good.data(), good.size(), &out));
}

// lcm-gen's decoder would resize to these lengths before noticing the bytes are missing.
TEST(Codec, HugeLengthFieldsAreRejectedBeforeDecoding) {
  ASSERT_TRUE(LayoutTableOk());
  const Bytes good = Encode(MakeGradient());
  pev::gradient_t out{};
  for (uint32_t len : {0x7fffffffu, 0x10000000u, 0x01000000u, 4097u}) {
    Bytes b = good;
    for (int i = 0; i < 4; ++i) b[44 + i] = static_cast<uint8_t>(len >> (24 - 8 * i));
    EXPECT_FALSE(LayoutPlausible("gradient_t", b.data(), b.size())) << len;
    EXPECT_FALSE(Decode(b.data(), b.size(), &out)) << len;
  }
  // A zero outer length with a huge inner one is a valid empty array; huge outer, zero inner
  // is not (the decoder would allocate the outer vector).
  pev::flux_t f = MakeFlux();
  f.num_edges = 0;
  f.peer = {};
  f.cumulative = f.last = {};
  Bytes flux = Encode(f);
  EXPECT_TRUE(LayoutPlausible("flux_t", flux.data(), flux.size()));
  for (int i = 0; i < 4; ++i) flux[48 + i] = i == 0 ? 0x7f : 0xff;  // num_edges
  for (int i = 0; i < 4; ++i) flux[44 + i] = 0;                     // num_active
  EXPECT_FALSE(Decode(flux.data(), flux.size(), &f));
  EXPECT_TRUE(LayoutPlausible("unknown_t", nullptr, 0));
}

// A string must be NUL-terminated with no NUL inside: lcm-gen's encoder writes strlen() + 1
// bytes, so "feasibility\0drift" decoded to a message that could not be re-encoded (found by
// fuzz_decode_gradient_t; test/fuzz/corpus/fuzz_decode_gradient_t/crash-embedded-nul-*).
TEST(Codec, StringsWithInnerOrMissingNulAreUndecodable) {
  const pev::gradient_t g = MakeGradient();  // criterion "feasibility_drift"
  const Bytes good = Encode(g);
  pev::gradient_t out{};
  ASSERT_TRUE(Decode(good.data(), good.size(), &out));
  const std::string needle = "feasibility_drift";
  const auto at = std::search(good.begin(), good.end(), needle.begin(), needle.end()) - good.begin();
  ASSERT_LT(static_cast<size_t>(at), good.size());
  Bytes inner = good;
  inner[static_cast<size_t>(at) + 11] = 0;  // the '_'
  EXPECT_FALSE(Decode(inner.data(), inner.size(), &out));
  Bytes unterminated = good;
  unterminated[static_cast<size_t>(at) + needle.size()] = 'x';  // the terminating NUL
  EXPECT_FALSE(Decode(unterminated.data(), unterminated.size(), &out));
}

TEST(Codec, InconsistentShapesAreNotPublished) {
  LcmBus bus("memq://");
  pev::gradient_t g = MakeGradient();
  g.z.pop_back();  // lcm-gen's encoder would read past the end
  EXPECT_FALSE(ShapeOk(g));
  EXPECT_TRUE(Encode(g).empty());
  EXPECT_FALSE(PublishMessage(bus, "X", g));
  pev::flux_t f = MakeFlux();
  f.cumulative[1].push_back(1.0);
  EXPECT_FALSE(PublishMessage(bus, "X", f));
  pev::plan_t p = MakePlan();
  p.stations = -1;
  EXPECT_FALSE(PublishMessage(bus, "X", p));
  EXPECT_TRUE(ShapeOk(MakeHorizon()) && ShapeOk(MakeAgentProblem()) && ShapeOk(MakeFlux()) &&
              ShapeOk(MakeAllocation()) && ShapeOk(MakePlan()) && ShapeOk(MakeBenchmark()));
}

TEST(Codec, ReadFingerprintMatchesGeneratedHash) {
  const Bytes raw = Encode(MakePlan());
  int64_t fp = 0;
  ASSERT_TRUE(ReadFingerprint(raw.data(), raw.size(), &fp));
  EXPECT_EQ(fp, pev::plan_t::getHash());
  EXPECT_FALSE(ReadFingerprint(raw.data(), 7, &fp));
}

}  // namespace
}  // namespace pevsched
