// pev-gap on hostile logs (issue 11 §5): one message's claim (a sender id, n, T, a payload
// length) must not size the tool's work. Each test bounds what the tool may produce or hold by
// sizes and counts (output bytes, peak RSS, exit code), never by seconds.
#include <sys/wait.h>
#include <unistd.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <string>

#include <gtest/gtest.h>
#include <nlohmann/json.hpp>

#include "support/scratch.hpp"
#include "transport/hostile_logs.hpp"

namespace pevsched::testing {
namespace {

namespace fs = std::filesystem;

class GapHostile : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = Scratch(std::string("gap_hostile_") + ::testing::UnitTest::GetInstance()->current_test_info()->name());
  }
  void TearDown() override { fs::remove_all(dir_); }

  ToolRun Gap(const std::vector<std::string>& extra = {}) {
    std::vector<std::string> argv = {Tool("pev-gap"), log().string(), "--out", (dir_ / "out").string(), "--no-plots"};
    argv.insert(argv.end(), extra.begin(), extra.end());
    return RunArgv(argv, dir_);
  }
  nlohmann::json Summary() {
    std::ifstream in(dir_ / "out" / "summary.json");
    return in ? nlohmann::json::parse(in) : nlohmann::json();
  }
  fs::path log() const { return dir_ / "hostile.lcmlog"; }
  std::string Stderr() { return ReadText(dir_ / "stderr"); }
  fs::path dir_;
};

// 230 bytes claiming sender 0x7fff0000: HEAD sized n from it and aborted on bad_alloc.
TEST_F(GapHostile, HugeSenderIdIsRejectedNotAllocated) {
  {
    LogWriter w(log().string());
    ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 1000, HostileGradient(0x7fff0000, 1, 8, 8)));
  }
  const ToolRun r = Gap();
  EXPECT_EQ(r.signal, 0) << Stderr();
  EXPECT_EQ(r.code, 3) << Stderr();  // no horizon left: incomplete, as docs/gap.md "pev-gap" says
  EXPECT_EQ(Summary().value("rejected", -1), 1);
  EXPECT_LT(r.max_rss_kb, 200 * 1024);
}

// A horizon of T = 100 000 and a few thousand one-slot gradients, each its own iteration:
// HEAD wrote T lines of states.csv per iteration (3.47 GB from a 1 MB log).
TEST_F(GapHostile, HugeHorizonIsRejectedByDefault) {
  {
    LogWriter w(log().string());
    ASSERT_TRUE(WriteMessage(w, "PEV_HORIZON", 1000, HostileHorizon(1, 100000)));
    for (int k = 0; k < 2000; ++k)
      ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 2000 + k, HostileGradient(0, k, 100000, 1)));
  }
  const ToolRun r = Gap();
  EXPECT_EQ(r.signal, 0) << Stderr();
  EXPECT_EQ(r.code, 3) << Stderr();
  EXPECT_EQ(Summary().value("rejected", -1), 2001);
  EXPECT_LT(SizeOr0(dir_ / "out" / "states.csv") + SizeOr0(dir_ / "out" / "gap.csv"), 4096u);
}

// The same horizon allowed with --max-slots: the output grows with the log, not with T per
// iteration, and no n x T state is held for messages that carry one value each.
TEST_F(GapHostile, AllowedHugeHorizonStaysLinearInTheLog) {
  {
    LogWriter w(log().string());
    ASSERT_TRUE(WriteMessage(w, "PEV_HORIZON", 1000, HostileHorizon(1, 100000)));
    for (int k = 0; k < 2000; ++k)
      ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 2000 + k, HostileGradient(0, k, 100000, 1)));
  }
  const ToolRun r = Gap({"--max-slots", "100000"});
  EXPECT_EQ(r.signal, 0) << Stderr();
  EXPECT_EQ(r.code, 3) << Stderr();  // no problems, no benchmark: incomplete
  const nlohmann::json s = Summary();
  ASSERT_EQ(s["horizons"].size(), 1u);
  EXPECT_EQ(s["horizons"][0]["iterations"], 2000);
  const auto out = SizeOr0(dir_ / "out" / "states.csv") + SizeOr0(dir_ / "out" / "gap.csv");
  EXPECT_LT(out, 2 * SizeOr0(log()));
  EXPECT_LT(r.max_rss_kb, 200 * 1024);
}

// pev-gap streams the gradients in a second pass: it holds a reorder window of iterations,
// not the log. HEAD kept every gradient, so 4 agents x 2400 iterations of 500-slot gradients
// (a 77 MB log) held 77 MB. Here four times the log may add an eighth of the growth at most.
TEST_F(GapHostile, MemoryDoesNotGrowWithTheLog) {
  auto run = [&](int iterations, uintmax_t* log_bytes) {
    fs::remove(log());
    // Written by a child that exits: a child's peak RSS counts the image it was forked from,
    // so this process must not grow with the log it writes (under ASan its freed memory
    // would stay resident in the quarantine).
    const pid_t writer = ::fork();
    if (writer == 0) {
      LogWriter w(log().string());
      bool ok = WriteMessage(w, "PEV_HORIZON", 1000, HostileHorizon(3, 500));
      for (int k = 0; k < iterations; ++k)
        for (int i = 0; i < 4; ++i)
          ok = WriteMessage(w, "PEV_GRADIENT", 2000 + 4 * k + i, HostileGradient(i, k, 500, 500)) && ok;
      ok = w.Close() && ok;
      ::_exit(ok ? 0 : 1);
    }
    int status = -1;
    EXPECT_EQ(::waitpid(writer, &status, 0), writer);
    EXPECT_TRUE(WIFEXITED(status) && WEXITSTATUS(status) == 0) << "the log writer failed";
    *log_bytes = SizeOr0(log());
    const ToolRun r = Gap();
    EXPECT_EQ(r.signal, 0) << Stderr();
    EXPECT_EQ(r.code, 3) << Stderr();  // no problems, no benchmark: incomplete
    const nlohmann::json s = Summary();
    EXPECT_EQ(s["horizons"][0]["iterations"], iterations);
    return r.max_rss_kb;
  };
  // Under AddressSanitizer (tools/run_sanitized_tests.sh) freed memory is held in a quarantine
  // of up to 256 MB, so the peak RSS grows with what was ever allocated, not with what is
  // live: the tool's children run without it. (Without ASan the variable is not read.)
  const char* asan = std::getenv("ASAN_OPTIONS");
  const std::string saved = asan ? asan : "";
  ::setenv("ASAN_OPTIONS", (saved + ":quarantine_size_mb=0:thread_local_quarantine_size_kb=0").c_str(), 1);
  uintmax_t small_log = 0, big_log = 0;
  const long small_rss = run(600, &small_log);
  const long big_rss = run(2400, &big_log);
  if (asan) {
    ::setenv("ASAN_OPTIONS", saved.c_str(), 1);
  } else {
    ::unsetenv("ASAN_OPTIONS");
  }
  ASSERT_GT(big_log, small_log + 50'000'000u);
  EXPECT_LT(big_rss - small_rss, static_cast<long>((big_log - small_log) / 1024 / 8))
      << "peak RSS " << small_rss << " kB on " << small_log << " B, " << big_rss << " kB on " << big_log << " B";
}

// A 2 GB sparse file holding one well-framed event: HEAD read it into memory twice (4.1 GB).
TEST_F(GapHostile, OversizedEventIsSkippedUnread) {
  ASSERT_TRUE(WriteSparseEvent(log(), 0x7fff0000));
  const ToolRun r = Gap();
  EXPECT_EQ(r.signal, 0) << Stderr();
  EXPECT_EQ(r.code, 3) << Stderr();
  EXPECT_EQ(Summary().value("oversized", -1), 1);
  EXPECT_LT(r.max_rss_kb, 200 * 1024);
}

// A criterion that is not UTF-8 (any bytes decode): HEAD's summary.json dump threw, so pev-gap
// wrote nothing and exited 2. Found by review while writing the fuzz harnesses.
TEST_F(GapHostile, NonUtf8CriterionStillWritesTheSummary) {
  {
    LogWriter w(log().string());
    pev::gradient_t g = HostileGradient(0, 3, 1, 1);
    g.finished = pev::gradient_t::FINISH_HERE;
    g.criterion = "\xff\xfe drift";
    ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 1000, g));
  }
  const ToolRun r = Gap();
  EXPECT_EQ(r.code, 3) << Stderr();
  const nlohmann::json s = Summary();
  ASSERT_EQ(s["horizons"].size(), 1u);
  EXPECT_EQ(s["horizons"][0]["termination"]["criterion"], "\xef\xbf\xbd\xef\xbf\xbd drift");
}

// A gradient at iteration INT32_MIN saying FINISH_PREVIOUS: the termination iteration k - 1
// overflowed (UBSan). Negative iterations are rejected like other impossible claims.
TEST_F(GapHostile, NegativeIterationIsRejected) {
  {
    LogWriter w(log().string());
    pev::gradient_t g = HostileGradient(0, std::numeric_limits<int32_t>::min(), 1, 1);
    g.finished = pev::gradient_t::FINISH_PREVIOUS;
    ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 1000, g));
  }
  const ToolRun r = Gap();
  EXPECT_EQ(r.signal, 0) << Stderr();
  EXPECT_EQ(r.code, 3) << Stderr();
  EXPECT_EQ(Summary().value("rejected", -1), 1);
}

TEST_F(GapHostile, LimitsAreCheckedOnTheCommandLine) {
  {
    LogWriter w(log().string());
    ASSERT_TRUE(WriteMessage(w, "PEV_GRADIENT", 1000, HostileGradient(0, 1, 8, 8)));
  }
  EXPECT_EQ(Gap({"--max-slots", "0"}).code, 2);
  EXPECT_EQ(Gap({"--max-agents", "-1"}).code, 2);
}

}  // namespace
}  // namespace pevsched::testing
