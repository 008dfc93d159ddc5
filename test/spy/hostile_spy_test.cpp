// pev-spy on hostile logs (issue 11 §5): distinct fingerprints by the hundred thousand (HEAD's
// per-channel list made that quadratic) and a 2 GB sparse event (HEAD held it twice in memory).
// Bounded by counts and sizes, never by seconds.
#include <cmath>
#include <filesystem>
#include <limits>
#include <fstream>
#include <random>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "spy/channel_stats.hpp"
#include "support/scratch.hpp"
#include "transport/hostile_logs.hpp"

namespace pevsched::testing {
namespace {

namespace fs = std::filesystem;

// pev-spy's JSON, or null when it wrote none or not JSON (a hostile log may make it refuse).
nlohmann::json ReadJsonOrNull(const fs::path& p) {
  std::ifstream in(p);
  return in ? nlohmann::json::parse(in, nullptr, false) : nlohmann::json();
}

// The work per message is bounded because the per-channel fingerprint list is: 100 000 random
// fingerprints leave at most kMaxUnknownHashes tracked, and every message is still counted.
TEST(SpyHostile, RandomFingerprintsAreBoundedPerChannel) {
  ChannelStats stats;
  std::mt19937_64 rng(11);
  const std::vector<uint8_t> real = Encode(HostileGradient(0, 0, 4, 4));
  for (int i = 0; i < 100000; ++i) {
    std::vector<uint8_t> bytes(16);
    const uint64_t fp = rng();
    for (int b = 0; b < 8; ++b) bytes[b] = static_cast<uint8_t>(fp >> (56 - 8 * b));
    stats.Add("NOISE", i, bytes.data(), bytes.size());
    if (i % 10 == 0) stats.Add("NOISE", i, real.data(), real.size());
  }
  EXPECT_LE(stats.tracked_fingerprints("NOISE"), 1 + ChannelStats::kMaxUnknownHashes);
  const auto rows = stats.Rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].msgs, 110000);
  EXPECT_EQ(rows[0].type, "gradient_t");  // the known type wins, as before
  EXPECT_EQ(rows[0].undecodable, 100000);
}

// The end-to-end version: 100 000 distinct fingerprints through the real binary.
TEST(SpyHostile, ManyFingerprintLogReadsToTheEnd) {
  const fs::path d = Scratch("fingerprints");
  const fs::path log = d / "fp.lcmlog";
  {
    LogWriter w(log.string());
    std::vector<uint8_t> bytes(8);
    for (uint64_t i = 0; i < 100000; ++i) {
      const uint64_t fp = i * 0x9E3779B97F4A7C15ull;
      for (int b = 0; b < 8; ++b) bytes[b] = static_cast<uint8_t>(fp >> (56 - 8 * b));
      ASSERT_TRUE(w.Write("NOISE", static_cast<int64_t>(i), bytes.data(), bytes.size()));
    }
  }
  const ToolRun r = RunArgv({Tool("pev-spy"), log.string(), "--json"}, d);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.code, 0);
  const nlohmann::json rows = ReadJsonOrNull(d / "stdout");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["msgs"], 100000);
  EXPECT_EQ(rows[0]["undecodable"], 100000);  // as lcm-spy: a message of an unknown type is undecodable
  fs::remove_all(d);
}

// A 2 GB sparse file holding one well-framed event: counted (at its size) and skipped unread.
TEST(SpyHostile, OversizedEventIsCountedNotRead) {
  const fs::path d = Scratch("sparse");
  const fs::path log = d / "sparse.lcmlog";
  ASSERT_TRUE(WriteSparseEvent(log, 0x7fff0000));
  const ToolRun r = RunArgv({Tool("pev-spy"), log.string(), "--json"}, d);
  EXPECT_EQ(r.signal, 0);
  EXPECT_EQ(r.code, 0);  // well framed: not damage
  const nlohmann::json rows = ReadJsonOrNull(d / "stdout");
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["type"], "gradient_t");
  EXPECT_EQ(rows[0]["msgs"], 1);
  EXPECT_EQ(rows[0]["undecodable"], 1);
  EXPECT_LT(r.max_rss_kb, 200 * 1024);
  const ToolRun decode = RunArgv({Tool("pev-spy"), log.string(), "--decode", "PEV_GRADIENT"}, d);
  EXPECT_EQ(decode.code, 0);
  EXPECT_EQ(SizeOr0(d / "stdout"), 0u);
  EXPECT_LT(decode.max_rss_kb, 200 * 1024);
  fs::remove_all(d);
}

// Timestamps are the file's word too: INT64_MIN after INT64_MAX overflowed the inter-arrival
// time (UB, which the sanitizer build halts on). Found by review.
TEST(SpyHostile, ExtremeTimestampsAreNoOverflow) {
  ChannelStats stats;
  const std::vector<uint8_t> g = Encode(HostileGradient(0, 0, 1, 1));
  for (const int64_t t : {std::numeric_limits<int64_t>::max(), std::numeric_limits<int64_t>::min(),
                          std::numeric_limits<int64_t>::max()})
    stats.Add("EDGE", t, g.data(), g.size());
  const auto rows = stats.Rows();
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0].msgs, 3);
  EXPECT_TRUE(std::isfinite(rows[0].jitter_ms));
  EXPECT_EQ(rows[0].hz, 0.0);  // no positive span
}

}  // namespace
}  // namespace pevsched::testing
