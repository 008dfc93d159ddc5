// Event logs: write/read, LogBus in both modes, and damaged logs read up to the damage.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
#include <iterator>
#include <random>
#include <stdexcept>
#include <string>
#include <vector>

#include "messages.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/scratch.hpp"
#include "protocol/codec.hpp"
#include "transport/event_log.hpp"
#include "transport/log_bus.hpp"

namespace pevsched {
namespace {

using namespace pevsched::testing;
using Bytes = std::vector<uint8_t>;
namespace fs = std::filesystem;

struct Sent {
  std::string channel;
  int64_t utime;
  Bytes data;
};

// Ten events of assorted types and sizes; returns them and each event's byte offset.
std::vector<Sent> WriteSample(const fs::path& path, std::vector<int64_t>* offsets = nullptr) {
  std::vector<Sent> sent;
  for (int i = 0; i < 10; ++i) {
    Bytes data = i % 3 == 0   ? Encode(MakeFlux())
                 : i % 3 == 1 ? Encode(MakeGradient(1, i, i))
                              : Encode(MakePlan());
    sent.push_back({"CH_" + std::to_string(i % 3), 1'700'000'000'000'000 + 1000 * i, data});
  }
  LogWriter w(path.string());
  EXPECT_TRUE(w.good()) << w.error();
  int64_t offset = 0;
  for (const Sent& s : sent) {
    if (offsets) offsets->push_back(offset);
    offset += 28 + static_cast<int64_t>(s.channel.size() + s.data.size());
    EXPECT_TRUE(w.Write(s.channel, s.utime, s.data.data(), s.data.size()));
  }
  EXPECT_TRUE(w.Close()) << w.error();
  EXPECT_EQ(w.events_written(), 10);
  return sent;
}

Bytes Slurp(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  return Bytes(std::istreambuf_iterator<char>(in), {});
}
void Dump(const fs::path& p, const Bytes& b) {
  std::ofstream(p, std::ios::binary).write(reinterpret_cast<const char*>(b.data()),
                                            static_cast<std::streamsize>(b.size()));
}

std::vector<LogRecord> ReadAll(const fs::path& p, bool resync, LogReader** keep = nullptr) {
  static std::unique_ptr<LogReader> last;
  last = std::make_unique<LogReader>(p.string(), LogReaderOptions{resync});
  std::vector<LogRecord> out;
  LogRecord r;
  while (last->Next(&r)) out.push_back(r);
  if (keep) *keep = last.get();
  return out;
}

// The records are exactly sent[i] for i in indices, intact and decodable.
void ExpectRecords(const std::vector<LogRecord>& got, const std::vector<Sent>& sent,
                   const std::vector<int>& indices) {
  ASSERT_EQ(got.size(), indices.size());
  for (size_t k = 0; k < got.size(); ++k) {
    const Sent& s = sent[static_cast<size_t>(indices[k])];
    EXPECT_EQ(got[k].channel, s.channel) << k;
    EXPECT_EQ(got[k].timestamp, s.utime) << k;
    EXPECT_EQ(got[k].data, s.data) << k;
  }
}

std::vector<int> Range(int from, int to) {
  std::vector<int> v;
  for (int i = from; i < to; ++i) v.push_back(i);
  return v;
}

TEST(EventLog, WritesAndReadsBackEveryEvent) {
  const auto dir = ScratchDir("log_rw");
  const auto sent = WriteSample(dir / "a.lcmlog");
  LogReader* r = nullptr;
  const auto got = ReadAll(dir / "a.lcmlog", false, &r);
  ExpectRecords(got, sent, Range(0, 10));
  for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].eventnum, static_cast<int64_t>(i));
  EXPECT_TRUE(r->at_end());
  EXPECT_FALSE(r->damaged());
  EXPECT_EQ(r->error(), "");
  EXPECT_EQ(r->skipped_bytes(), 0);
}

TEST(EventLog, MissingAndEmptyFiles) {
  const auto dir = ScratchDir("log_empty");
  LogReader missing((dir / "nope").string());
  EXPECT_FALSE(missing.good());
  EXPECT_NE(missing.error(), "");
  LogRecord r;
  EXPECT_FALSE(missing.Next(&r));
  Dump(dir / "empty", {});
  LogReader empty((dir / "empty").string());
  EXPECT_TRUE(empty.good());
  EXPECT_FALSE(empty.Next(&r));
  EXPECT_FALSE(empty.damaged());
  LogWriter bad((dir / "no_such_dir" / "x").string());
  EXPECT_FALSE(bad.good());
  EXPECT_NE(bad.error(), "");
  EXPECT_FALSE(bad.Write("A", 0, "x", 1));
}

// Cut inside event 7: its magic, header, channel and data. Events 0..6 survive.
TEST(EventLog, TruncatedLogIsReadUpToTheCut) {
  const auto dir = ScratchDir("log_cut");
  std::vector<int64_t> at;
  const auto sent = WriteSample(dir / "full", &at);
  const Bytes full = Slurp(dir / "full");
  for (int64_t cut : {at[7] + 2, at[7] + 10, at[7] + 30, at[7] + 40, at[8] - 1}) {
    SCOPED_TRACE("cut at " + std::to_string(cut));
    Dump(dir / "cut", Bytes(full.begin(), full.begin() + cut));
    for (bool resync : {false, true}) {
      LogReader* r = nullptr;
      ExpectRecords(ReadAll(dir / "cut", resync, &r), sent, Range(0, 7));
      EXPECT_TRUE(r->damaged());
      EXPECT_NE(r->error().find("truncated"), std::string::npos) << r->error();
      EXPECT_TRUE(r->at_end());
    }
  }
  // Cut exactly between events: a shorter but intact log.
  Dump(dir / "cut", Bytes(full.begin(), full.begin() + at[7]));
  LogReader* r = nullptr;
  ExpectRecords(ReadAll(dir / "cut", false, &r), sent, Range(0, 7));
  EXPECT_FALSE(r->damaged());
}

Bytes Garbage(size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  Bytes b(n);
  for (auto& x : b) x = static_cast<uint8_t>(rng());
  return b;
}

Bytes InsertAt(const Bytes& base, int64_t at, const Bytes& junk) {
  Bytes out(base.begin(), base.begin() + at);
  out.insert(out.end(), junk.begin(), junk.end());
  out.insert(out.end(), base.begin() + at, base.end());
  return out;
}

TEST(EventLog, GarbageInsertedIsReportedAndSkippedOnlyWithResync) {
  const auto dir = ScratchDir("log_junk");
  std::vector<int64_t> at;
  const auto sent = WriteSample(dir / "full", &at);
  const Bytes full = Slurp(dir / "full");
  const Bytes junk = Garbage(37, 11);
  // Inside event 4's data, and between events 4 and 5: event 4 cannot be trusted either way.
  for (int64_t where : {at[4] + 60, at[5]}) {
    SCOPED_TRACE("garbage at " + std::to_string(where));
    Dump(dir / "bad", InsertAt(full, where, junk));
    LogReader* r = nullptr;
    ExpectRecords(ReadAll(dir / "bad", false, &r), sent, Range(0, 4));
    EXPECT_TRUE(r->damaged());
    EXPECT_NE(r->error().find("not followed by an event header"), std::string::npos) << r->error();
    std::vector<int> survivors = Range(0, 4);
    for (int i = 5; i < 10; ++i) survivors.push_back(i);
    ExpectRecords(ReadAll(dir / "bad", true, &r), sent, survivors);
    EXPECT_TRUE(r->damaged());
    EXPECT_EQ(r->damage_count(), 1);
    EXPECT_EQ(r->skipped_bytes(), at[5] - at[4] + static_cast<int64_t>(junk.size()));
  }
  // Before the first event.
  Dump(dir / "bad", InsertAt(full, 0, junk));
  LogReader* r = nullptr;
  EXPECT_TRUE(ReadAll(dir / "bad", false, &r).empty());
  EXPECT_TRUE(r->damaged());
  ExpectRecords(ReadAll(dir / "bad", true, &r), sent, Range(0, 10));
  EXPECT_EQ(r->skipped_bytes(), static_cast<int64_t>(junk.size()));
  // Appended after the last event: everything is read, the tail is reported.
  Bytes tail = full;
  tail.insert(tail.end(), junk.begin(), junk.end());
  Dump(dir / "bad", tail);
  ExpectRecords(ReadAll(dir / "bad", false, &r), sent, Range(0, 9));  // event 9 is suspect
  EXPECT_TRUE(r->damaged());
}

TEST(EventLog, GarbageFilesAndLyingHeadersNeverCrash) {
  const auto dir = ScratchDir("log_lies");
  for (unsigned seed = 0; seed < 20; ++seed) {
    Dump(dir / "junk", Garbage(4096 + seed * 97, seed));
    for (bool resync : {false, true}) {
      LogReader* r = nullptr;
      EXPECT_TRUE(ReadAll(dir / "junk", resync, &r).empty());
      EXPECT_TRUE(r->damaged());
    }
  }
  // A valid magic with a 2 GB data length, and one with an absurd channel length.
  Bytes lie = {0xED, 0xA1, 0xDA, 0x01, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0, 0,
               0, 0, 0, 1, 0x7f, 0xff, 0xff, 0xff, 'A', 1, 2, 3};
  Dump(dir / "lie", lie);
  LogReader* r = nullptr;
  EXPECT_TRUE(ReadAll(dir / "lie", true, &r).empty());
  EXPECT_NE(r->error().find("truncated event"), std::string::npos) << r->error();
  lie[20] = 0x7f;  // channel length 0x7f000001
  Dump(dir / "lie", lie);
  EXPECT_TRUE(ReadAll(dir / "lie", false, &r).empty());
  EXPECT_NE(r->error().find("implausible"), std::string::npos) << r->error();
}

// Resync over many random corruptions: whatever is delivered must be an original event.
TEST(EventLog, RandomDamageOnlyEverYieldsOriginalEvents) {
  const auto dir = ScratchDir("log_fuzz");
  const auto sent = WriteSample(dir / "full");
  const Bytes full = Slurp(dir / "full");
  std::mt19937 rng(5);
  for (int trial = 0; trial < 200; ++trial) {
    Bytes b = full;
    const auto junk = Garbage(1 + rng() % 50, static_cast<unsigned>(trial));
    b = InsertAt(b, static_cast<int64_t>(rng() % b.size()), junk);
    if (trial % 2) b.resize(b.size() - rng() % 300);
    Dump(dir / "bad", b);
    for (const LogRecord& rec : ReadAll(dir / "bad", true)) {
      bool original = false;
      for (const Sent& s : sent) original = original || (s.data == rec.data && s.channel == rec.channel);
      EXPECT_TRUE(original) << "trial " << trial << " offset " << rec.offset;
    }
  }
}

TEST(LogBus, ReadModeDeliversMatchingEventsOneByOne) {
  const auto dir = ScratchDir("logbus_read");
  const auto sent = WriteSample(dir / "a.lcmlog");
  LogBus bus((dir / "a.lcmlog").string(), LogBus::Mode::kRead);
  ASSERT_TRUE(bus.good()) << bus.error();
  std::vector<Bytes> got;
  std::vector<int64_t> stamps;
  bus.Subscribe("CH_1", [&](const ReceivedMessage& m) {
    const auto* p = static_cast<const uint8_t*>(m.data);
    got.emplace_back(p, p + m.size);
    stamps.push_back(m.receive_utime);
  });
  int calls = 0;
  while (bus.Handle(0) > 0) ++calls;
  EXPECT_EQ(calls, 3);  // events 1, 4, 7
  ASSERT_EQ(got.size(), 3u);
  for (size_t k = 0; k < 3; ++k) {
    EXPECT_EQ(got[k], sent[1 + 3 * k].data);
    EXPECT_EQ(stamps[k], sent[1 + 3 * k].utime);
  }
  EXPECT_TRUE(bus.at_end());
  EXPECT_FALSE(bus.damaged());
  EXPECT_EQ(bus.events_read(), 10);
  EXPECT_EQ(bus.Handle(0), 0);
}

TEST(LogBus, ReadModeHandlerExceptionIsRethrownAndReadingContinues) {
  const auto dir = ScratchDir("logbus_throw");
  WriteSample(dir / "a.lcmlog");
  LogBus bus((dir / "a.lcmlog").string(), LogBus::Mode::kRead);
  int seen = 0;
  bus.Subscribe("CH_0", [](const ReceivedMessage&) { throw std::runtime_error("boom"); });
  bus.Subscribe(".*", [&](const ReceivedMessage&) { ++seen; });
  int throws = 0;
  for (int i = 0; i < 20 && !bus.at_end(); ++i) {
    try {
      bus.Handle(0);
    } catch (const std::runtime_error&) {
      ++throws;
    }
  }
  EXPECT_EQ(throws, 4);  // events 0, 3, 6, 9
  EXPECT_EQ(seen, 10);
}

TEST(LogBus, ReadModeReportsDamage) {
  const auto dir = ScratchDir("logbus_damage");
  std::vector<int64_t> at;
  WriteSample(dir / "full", &at);
  const Bytes full = Slurp(dir / "full");
  Dump(dir / "cut", Bytes(full.begin(), full.begin() + at[6] + 33));
  LogBus bus((dir / "cut").string(), LogBus::Mode::kRead, {.resync = false, .max_per_handle = 100});
  int seen = 0;
  bus.Subscribe(".*", [&](const ReceivedMessage& m) {
    pev::flux_t f;
    pev::gradient_t g;
    pev::plan_t p;
    EXPECT_TRUE(Decode(m, &f) || Decode(m, &g) || Decode(m, &p));
    ++seen;
  });
  EXPECT_EQ(bus.Handle(0), 6);
  EXPECT_EQ(seen, 6);
  EXPECT_TRUE(bus.at_end());
  EXPECT_TRUE(bus.damaged());
  EXPECT_NE(bus.error().find("truncated"), std::string::npos);
}

TEST(LogBus, WriteModeAppendsAndDeliversToItsOwnSubscribers) {
  const auto dir = ScratchDir("logbus_write");
  const auto path = (dir / "w.lcmlog").string();
  {
    LogBus bus(path, LogBus::Mode::kWrite);
    ASSERT_TRUE(bus.good()) << bus.error();
    std::vector<std::string> loop;
    bus.Subscribe("P.*", [&](const ReceivedMessage& m) {
      loop.push_back(m.channel);
      if (m.channel == "PING") PublishMessage(bus, "PONG", MakePlan());  // lands next Handle
    });
    ASSERT_TRUE(PublishMessage(bus, "PING", MakeGradient()));
    ASSERT_TRUE(PublishMessage(bus, "OTHER", MakeFlux()));
    EXPECT_EQ(bus.Handle(0), 1);
    EXPECT_EQ(bus.Handle(0), 1);
    EXPECT_EQ(bus.Handle(0), 0);
    EXPECT_EQ(loop, (std::vector<std::string>{"PING", "PONG"}));
    EXPECT_TRUE(bus.Close());
  }
  LogReader* r = nullptr;
  const auto got = ReadAll(path, false, &r);
  ASSERT_EQ(got.size(), 3u);
  EXPECT_EQ(got[0].channel, "PING");
  EXPECT_EQ(got[1].channel, "OTHER");
  EXPECT_EQ(got[2].channel, "PONG");
  EXPECT_EQ(got[2].data, Encode(MakePlan()));
  EXPECT_FALSE(r->damaged());
}

}  // namespace
}  // namespace pevsched
