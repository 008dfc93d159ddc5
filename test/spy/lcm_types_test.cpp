// pev-spy --types: .lcm files read at run time. Fingerprints against lcm-gen's generated C++
// (msgs/*.lcm and another project's test/spy/types/*.lcm), the generic decode against lcm-gen's
// encoder and decoder, bad files refused naming file and line, and lcm-spy's columns.
#include <filesystem>
#include <random>
#include <fstream>
#include <string>
#include <vector>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "pev/agent_problem_t.hpp"
#include "pev/allocation_t.hpp"
#include "pev/benchmark_t.hpp"
#include "pev/flux_t.hpp"
#include "pev/gradient_t.hpp"
#include "pev/header_t.hpp"
#include "pev/horizon_t.hpp"
#include "pev/plan_t.hpp"
#include "robot/pose_t.hpp"
#include "robot/vec_t.hpp"
#include "spy/channel_stats.hpp"
#include "spy/lcm_types.hpp"
#include "spy/spy_types.hpp"
#include "transport/auth_envelope.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"
#include "support/scratch.hpp"
#include "transport/hostile_logs.hpp"
#include "transport/messages.hpp"

namespace pevsched::testing {
namespace {

namespace fs = std::filesystem;

const std::string kForeignTypes = SourceDir() + "/test/spy/types";

LcmTypes Load(const std::string& dir) {
  LcmTypes types;
  std::string error;
  EXPECT_TRUE(types.LoadDirectory(dir, &error)) << error;
  return types;
}

robot::pose_t Pose() {
  robot::pose_t p{};
  p.utime = -1234567890123LL;
  p.position.v[0] = 1.5;
  p.position.v[1] = -2.25;
  p.position.v[2] = 1e300;
  p.yaw = 0.75f;
  p.ok = true;
  p.tag = 200;  // above int8's range: a byte is unsigned
  p.num_ranges = 3;
  p.ranges = {0.5f, -1.0f, 3.25f};
  p.raw[0] = 0;
  p.raw[1] = 255;
  p.name = "rover one";
  p.corners.assign(3, std::vector<robot::vec_t>(2));
  for (int i = 0; i < 3; ++i)
    for (int j = 0; j < 2; ++j)
      for (int k = 0; k < 3; ++k) p.corners[i][j].v[k] = 100 * i + 10 * j + k;
  p.flags = -7;
  p.mode = 3;
  p.labels = {"a", "", "ünïcode"};
  return p;
}

TEST(LcmTypes, FingerprintsOfOurTypesAreLcmGens) {
  const LcmTypes types = Load(SourceDir() + "/msgs");
  ASSERT_EQ(types.size(), 8u);
  const std::vector<std::pair<const char*, int64_t>> expected = {
      {"pev.header_t", pev::header_t::getHash()},       {"pev.horizon_t", pev::horizon_t::getHash()},
      {"pev.agent_problem_t", pev::agent_problem_t::getHash()}, {"pev.gradient_t", pev::gradient_t::getHash()},
      {"pev.flux_t", pev::flux_t::getHash()},           {"pev.allocation_t", pev::allocation_t::getHash()},
      {"pev.plan_t", pev::plan_t::getHash()},           {"pev.benchmark_t", pev::benchmark_t::getHash()}};
  for (const auto& [name, hash] : expected) {
    const LcmStruct* s = types.Find(name);
    ASSERT_NE(s, nullptr) << name;
    EXPECT_EQ(s->fingerprint, hash) << name;
  }
}

TEST(LcmTypes, FingerprintsOfAnotherProjectsTypesAreLcmGens) {
  const LcmTypes types = Load(kForeignTypes);
  ASSERT_NE(types.Find("robot.pose_t"), nullptr);
  ASSERT_NE(types.Find("robot.vec_t"), nullptr);
  EXPECT_EQ(types.Find("robot.pose_t")->fingerprint, robot::pose_t::getHash());
  EXPECT_EQ(types.Find("robot.vec_t")->fingerprint, robot::vec_t::getHash());
}

// Every one of our types, decoded generically, gives the JSON pev-spy builds from lcm-gen's
// decoder (spy_types.cpp), with and without the auth trailer.
TEST(LcmTypes, GenericDecodeOfOurTypesEqualsLcmGensDecode) {
  const LcmTypes types = Load(SourceDir() + "/msgs");
  const std::vector<std::vector<uint8_t>> messages = {
      Encode(MakeHorizon()), Encode(MakeSignalledHorizon()), Encode(MakeAgentProblem()), Encode(MakeGradient()), Encode(MakeFlux()),
      Encode(MakeAllocation()), Encode(MakePlan()), Encode(MakeBenchmark()), Encode(Header(3, 4, 5))};
  for (std::vector<uint8_t> bytes : messages) {
    ASSERT_FALSE(bytes.empty());
    nlohmann::json generic, generated;
    pev::header_t h;
    ASSERT_TRUE(DecodeToJson(bytes.data(), bytes.size(), &generated, &h));
    const LcmStruct* type = nullptr;
    ASSERT_TRUE(types.Decode(bytes.data(), bytes.size(), &generic, &type));
    EXPECT_EQ(generic, generated) << type->full_name;
    bytes.push_back(0);  // one byte too many, and no trailer: not this type
    EXPECT_FALSE(types.Decode(bytes.data(), bytes.size(), nullptr)) << type->full_name;
    bytes.pop_back();
    bytes.pop_back();  // one too few
    EXPECT_FALSE(types.Decode(bytes.data(), bytes.size(), nullptr)) << type->full_name;
  }
}

// A message of a type that is not ours, encoded by lcm-gen's C++, through the real binary: the
// table names its type and finds nothing undecodable, --decode prints every value set.
TEST(LcmTypes, SpyDecodesAnotherProjectsChannelWithTypes) {
  const fs::path d = Scratch("foreign");
  const fs::path log = d / "robot.lcmlog";
  const robot::pose_t pose = Pose();
  std::vector<uint8_t> bytes(static_cast<size_t>(pose.getEncodedSize()));
  ASSERT_EQ(pose.encode(bytes.data(), 0, static_cast<int>(bytes.size())), static_cast<int>(bytes.size()));
  {
    LogWriter w(log.string());
    for (int i = 0; i < 5; ++i) ASSERT_TRUE(w.Write("ROBOT_POSE", 1000 + i * 20'000, bytes.data(), bytes.size()));
    ASSERT_TRUE(w.Close());
  }
  const ToolRun table = RunArgv({Tool("pev-spy"), log.string(), "--json", "--types", kForeignTypes}, d);
  ASSERT_EQ(table.code, 0) << ReadText(d / "stderr");
  const nlohmann::json rows = nlohmann::json::parse(ReadText(d / "stdout"));
  ASSERT_EQ(rows.size(), 1u);
  EXPECT_EQ(rows[0]["type"], "robot.pose_t");
  EXPECT_EQ(rows[0]["undecodable"], 0);

  // Without the types it is unknown, and (as lcm-spy counts) every message undecodable.
  ASSERT_EQ(RunArgv({Tool("pev-spy"), log.string(), "--json"}, d).code, 0);
  const nlohmann::json unknown = nlohmann::json::parse(ReadText(d / "stdout"));
  EXPECT_EQ(unknown[0]["type"].get<std::string>().substr(0, 3), "?? ");
  EXPECT_EQ(unknown[0]["undecodable"], 5);

  const ToolRun dec = RunArgv({Tool("pev-spy"), log.string(), "--decode", "ROBOT_POSE", "--limit", "1",
                               "--types", kForeignTypes}, d);
  ASSERT_EQ(dec.code, 0) << ReadText(d / "stderr");
  const nlohmann::json line = nlohmann::json::parse(ReadText(d / "stdout"));
  EXPECT_EQ(line["type"], "robot.pose_t");
  const nlohmann::json& m = line["msg"];
  EXPECT_EQ(m["utime"], pose.utime);
  EXPECT_EQ(m["position"]["v"], nlohmann::json({1.5, -2.25, 1e300}));
  EXPECT_EQ(m["yaw"], 0.75);
  EXPECT_EQ(m["ok"], true);
  EXPECT_EQ(m["tag"], 200);
  EXPECT_EQ(m["num_ranges"], 3);
  EXPECT_EQ(m["ranges"], nlohmann::json({0.5, -1.0, 3.25}));
  EXPECT_EQ(m["raw"], nlohmann::json({0, 255}));
  EXPECT_EQ(m["name"], "rover one");
  ASSERT_EQ(m["corners"].size(), 3u);
  EXPECT_EQ(m["corners"][2][1]["v"], nlohmann::json({210.0, 211.0, 212.0}));
  EXPECT_EQ(m["flags"], -7);
  EXPECT_EQ(m["mode"], 3);
  EXPECT_EQ(m["labels"], nlohmann::json({"a", "", "ünïcode"}));
  fs::remove_all(d);
}

// Corrupt bytes of a known fingerprint never crash the generic decoder; a length the bytes
// cannot back is refused, and every strict prefix of a good message fails.
TEST(LcmTypes, CorruptBytesAreRefusedNotTrusted) {
  const LcmTypes types = Load(kForeignTypes);
  const robot::pose_t pose = Pose();
  std::vector<uint8_t> good(static_cast<size_t>(pose.getEncodedSize()));
  ASSERT_GT(pose.encode(good.data(), 0, static_cast<int>(good.size())), 0);
  for (size_t n = 0; n < good.size(); ++n) EXPECT_FALSE(types.Decode(good.data(), n, nullptr)) << n;
  std::vector<uint8_t> huge = good;
  const size_t num_ranges_at = 8 + 8 + 24 + 4 + 1 + 1;  // fingerprint, utime, position, yaw, ok, tag
  huge[num_ranges_at] = 0x7f;
  huge[num_ranges_at + 1] = 0xff;
  EXPECT_FALSE(types.Decode(huge.data(), huge.size(), nullptr));
  std::mt19937_64 rng(11);
  int decoded = 0;
  for (int trial = 0; trial < 20000; ++trial) {
    std::vector<uint8_t> bytes = good;
    for (int k = 0; k < 1 + trial % 4; ++k) bytes[8 + rng() % (bytes.size() - 8)] = static_cast<uint8_t>(rng());
    nlohmann::json out;
    if (types.Decode(bytes.data(), bytes.size(), &out)) {
      ++decoded;
      (void)out.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace);
    }
  }
  EXPECT_GT(decoded, 0);  // flipped doubles still decode: the walk is not just refusing everything
}

// Each bad file exits 2 naming the file, the line and what was expected; nothing on stdout.
TEST(LcmTypes, BadTypesFilesExit2NamingFileLineAndWhatWasExpected) {
  struct Case {
    const char* text;
    int line;
    const char* expected;
  };
  const std::vector<Case> cases = {
      {"package p;\nstruct a_t\n{\n  int32_t x\n}\n", 5, "expected ';', got '}'"},
      {"package p;\nstruct a_t {\n  nothere_t y;\n}\n", 3, "expected a known type for member 'y', got 'p.nothere_t'"},
      {"struct a_t {\n  double v[n];\n  int32_t n;\n}\n", 2, "expected an array size"},
      {"struct a_t {\n  int32_t n;\n  int32_t n;\n}\n", 3, "expected a member name not already used"},
      {"struct a_t {\n  double v[0];\n}\n", 2, "expected a constant array size > 0"},
      {"struct a_t {\n  double d;\n  int8_t v[d];\n}\n", 3, "expected an array size"},
      {"enum e_t { A, B }\n", 1, "expected 'struct'"},
      {"struct a_t {\n  /* never closed\n  int32_t x;\n}\n", 2, "expected a comment closed by '*/'"},
      {"struct a_t {\n  int32_t 9x;\n}\n", 2, "expected a member's name, got '9x'"},
      {"struct a_t {\n  int32_t x;\n", 3, "expected a member or '}', got 'the end of the file'"},
      {"struct a_t { int32_t x; }\nstruct a_t { int32_t y; }\n", 2, "expected a new type, got 'a_t'"},
  };
  const fs::path d = Scratch("bad");
  const fs::path log = d / "empty.lcmlog";
  {
    LogWriter w(log.string());
    ASSERT_TRUE(w.Close());
  }
  for (size_t i = 0; i < cases.size(); ++i) {
    const fs::path types = d / ("types" + std::to_string(i));
    fs::create_directories(types);
    std::ofstream(types / "ok.lcm") << "package p;\nstruct fine_t { int32_t x; }\n";
    std::ofstream(types / "x_bad.lcm") << cases[i].text;
    const ToolRun r = RunArgv({Tool("pev-spy"), log.string(), "--types", types.string()}, d);
    EXPECT_EQ(r.code, 2) << cases[i].text;
    const std::string err = ReadText(d / "stderr");
    const std::string where = (types / "x_bad.lcm").string() + ":" + std::to_string(cases[i].line) + ": ";
    EXPECT_NE(err.find(where + cases[i].expected), std::string::npos) << "wanted " << where << cases[i].expected
                                                                      << "\ngot " << err;
    EXPECT_EQ(ReadText(d / "stdout"), "");
  }
  const ToolRun none = RunArgv({Tool("pev-spy"), log.string(), "--types", (d / "missing").string()}, d);
  EXPECT_EQ(none.code, 2);
  EXPECT_NE(ReadText(d / "stderr").find("expected a directory of .lcm files"), std::string::npos);
  fs::remove_all(d);
}

// Fleet messages carry the auth trailer after the LCM payload: the table counts them decodable
// (the HEAD before this test counted every sealed message undecodable), ours and a --types one
// alike, and a trailer that is not one (its magic broken) leaves the message undecodable.
TEST(LcmTypes, SealedMessagesAreDecodableInTheTable) {
  ASSERT_TRUE(SodiumReady());
  const LcmTypes types = Load(kForeignTypes);
  const PairKey key{};
  const robot::pose_t pose = Pose();
  std::vector<uint8_t> foreign(static_cast<size_t>(pose.getEncodedSize()));
  ASSERT_GT(pose.encode(foreign.data(), 0, static_cast<int>(foreign.size())), 0);
  const std::vector<uint8_t> ours = Encode(MakeGradient());
  ChannelStats stats(&types);
  for (const auto& [channel, payload] : {std::pair{"OURS", ours}, std::pair{"THEIRS", foreign}}) {
    const std::vector<uint8_t> sealed = SealMacs(channel, payload.data(), payload.size(), TrailerFields{}, {{2, &key}});
    ASSERT_EQ(sealed.size(), payload.size() + kMacEntryBytes + kTailBytes);
    stats.Add(channel, 0, sealed.data(), sealed.size());
    std::vector<uint8_t> broken = sealed;
    broken[sealed.size() - 1] ^= 0xff;  // the trailer's magic (its last byte)
    stats.Add(channel, 1, broken.data(), broken.size());
  }
  const auto rows = stats.Rows();
  ASSERT_EQ(rows.size(), 2u);
  EXPECT_EQ(rows[0].type, "gradient_t");
  EXPECT_EQ(rows[0].undecodable, 1);
  EXPECT_EQ(rows[1].type, "robot.pose_t");
  EXPECT_EQ(rows[1].undecodable, 1);
}

// lcm-spy's columns (Spy.java's HzThread), worked by hand: windows of 1 s from the log's first
// event; the row shows the channel's last window with messages; jitter is the window's max
// interval less its min, the min starting at 9999 µs; intervals run across a window's start.
TEST(LcmSpyColumns, LastOneSecondWindowAsLcmSpyComputesIt) {
  ChannelStats stats;
  const std::vector<uint8_t> g = Encode(MakeGradient());
  const auto bytes = static_cast<double>(g.size());
  // A at 0, 0.2, 0.25 s, then 1.1, 1.15, 1.16 s (window 1: intervals 850, 50, 10 ms).
  for (const int64_t t : {0, 200'000, 250'000, 1'100'000, 1'150'000, 1'160'000}) stats.Add("A", t, g.data(), g.size());
  // B at 0.5 and 0.5013 s only: one window, intervals 1.3 ms (below lcm-spy's 9999 µs start).
  for (const int64_t t : {500'000, 501'300}) stats.Add("B", t, g.data(), g.size());
  // C once at 0.7 s: no interval.
  stats.Add("C", 700'000, g.data(), g.size());

  const auto rows = stats.Rows(true);
  ASSERT_EQ(rows.size(), 3u);
  EXPECT_DOUBLE_EQ(rows[0].hz, 3.0);
  EXPECT_DOUBLE_EQ(rows[0].period_ms, 1000.0 / 3);
  EXPECT_DOUBLE_EQ(rows[0].jitter_ms, (850'000 - 9999) / 1000.0);  // min(9999, 10000) = 9999
  EXPECT_DOUBLE_EQ(rows[0].bandwidth_kbs, 3 * bytes / 1024);
  EXPECT_DOUBLE_EQ(rows[1].hz, 2.0);
  EXPECT_DOUBLE_EQ(rows[1].jitter_ms, (1300 - 1300) / 1000.0);
  EXPECT_DOUBLE_EQ(rows[2].hz, 1.0);
  EXPECT_DOUBLE_EQ(rows[2].jitter_ms, 0.0);

  // The default columns stay whole-log figures.
  const auto whole = stats.Rows();
  EXPECT_DOUBLE_EQ(whole[0].hz, 5 / 1.16);
  EXPECT_EQ(whole[0].undecodable, 0);
}

}  // namespace
}  // namespace pevsched::testing
