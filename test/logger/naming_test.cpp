// pev-logger's command line against lcm-logger's (LCM's lcm_logger.c): file names, refusing to
// overwrite, the flags' meanings, disk sizes. In process; the real-process checks are in
// recorder_test.cpp.
#include <gtest/gtest.h>

#include <ctime>
#include <filesystem>
#include <fstream>
#include <vector>

#include "logger/disk_quota.hpp"
#include "logger/log_naming.hpp"
#include "logger/logger_cli.hpp"
#include "support/paths.hpp"
#include "support/process.hpp"
#include "support/scratch.hpp"

namespace pevsched::logger {
namespace {

using namespace pevsched::testing;
namespace fs = std::filesystem;

void Touch(const fs::path& p) { std::ofstream(p) << "x"; }

std::optional<int> Parse(std::vector<const char*> args, LoggerOptions* o) {
  args.insert(args.begin(), "pev-logger");
  return ParseLoggerArgs(static_cast<int>(args.size()), args.data(), o);
}

TEST(LogNamer, IncrementTakesTheFirstFreeNumberAndNeverAnExistingFile) {
  const ScratchDir dir("naming_increment");
  const std::string file = (dir / "run.lcmlog").string();
  Touch(file + ".00");
  Touch(file + ".01");
  Touch(file + ".03");
  NamingOptions n;
  n.file = file;
  n.increment = true;
  LogNamer namer(n);
  std::string error;
  EXPECT_EQ(namer.Next(0, &error), file + ".02");
  Touch(file + ".02");
  EXPECT_EQ(namer.Next(0, &error), file + ".04");  // .03 exists
  EXPECT_EQ(namer.Next(0, &error), file + ".05");  // counts on, as lcm-logger's splits do
}

TEST(LogNamer, RefusesAnExistingFileUnlessForcedOrAppending) {
  const ScratchDir dir("naming_refuse");
  const std::string file = (dir / "x.lcmlog").string();
  NamingOptions n;
  n.file = file;
  std::string error;
  EXPECT_EQ(LogNamer(n).Next(0, &error), file);  // not there yet
  Touch(file);
  EXPECT_FALSE(LogNamer(n).Next(0, &error).has_value());
  EXPECT_NE(error.find("refusing to overwrite"), std::string::npos) << error;
  EXPECT_NE(error.find(file), std::string::npos) << error;
  n.force = true;
  EXPECT_EQ(LogNamer(n).Next(0, &error), file);
  n.force = false;
  n.append = true;
  EXPECT_EQ(LogNamer(n).Next(0, &error), file);
}

TEST(LogNamer, StrftimeOnlyWithS) {
  const ScratchDir dir("naming_strftime");
  const std::time_t t = std::time(nullptr);
  NamingOptions n;
  n.file = (dir / "log-%Y").string();
  std::string error;
  EXPECT_EQ(LogNamer(n).Next(t, &error), n.file);  // the '%' kept as is
  n.strftime = true;
  std::tm tm{};
  localtime_r(&t, &tm);
  EXPECT_EQ(LogNamer(n).Next(t, &error), (dir / ("log-" + std::to_string(tm.tm_year + 1900))).string());
}

TEST(LoggerCli, NoFileMeansADatedNameWithStrftimeAndIncrement) {
  LoggerOptions o;
  ASSERT_FALSE(Parse({}, &o).has_value());
  EXPECT_EQ(o.naming.file, "lcmlog-%Y-%m-%d");
  EXPECT_TRUE(o.naming.strftime);
  EXPECT_TRUE(o.naming.increment);
  EXPECT_FALSE(o.naming.force);
  const std::time_t t = std::time(nullptr);
  char day[32];
  std::tm tm{};
  localtime_r(&t, &tm);
  std::strftime(day, sizeof day, "lcmlog-%Y-%m-%d", &tm);
  const ScratchDir dir("naming_default");
  const fs::path here = fs::current_path();
  fs::current_path(dir / ".");
  std::string error;
  const auto name = LogNamer(o.naming).Next(t, &error);
  fs::current_path(here);
  EXPECT_EQ(name, std::string(day) + ".00");
}

TEST(LoggerCli, LcmLoggersShortAndLongFlags) {
  LoggerOptions o;
  ASSERT_FALSE(Parse({"-c", "PEV_.*", "-l", "udpm://239.255.76.67:7667", "-v", "-f", "-s", "-q",
                      "-m", "12.5", "out.lcmlog"}, &o)
                   .has_value());
  EXPECT_EQ(o.channel, "PEV_.*");
  EXPECT_EQ(o.url, "udpm://239.255.76.67:7667");
  EXPECT_TRUE(o.invert);
  EXPECT_TRUE(o.naming.force);
  EXPECT_TRUE(o.naming.strftime);
  EXPECT_FALSE(o.naming.increment);
  EXPECT_TRUE(o.quiet);
  EXPECT_DOUBLE_EQ(o.max_unwritten_mb, 12.5);
  EXPECT_EQ(o.naming.file, "out.lcmlog");
  EXPECT_FALSE(o.self_test);
  EXPECT_FALSE(o.lean.has_value());

  LoggerOptions l;
  ASSERT_FALSE(Parse({"--channel=X", "--lcm-url=memq://", "--invert-channels", "--increment",
                      "--split-mb=0.5", "--strftime", "--max-unwritten-mb=3", "--quiet", "-a",
                      "--disk-quota=2GB", "--flush-interval=250", "f"}, &l)
                   .has_value());
  EXPECT_EQ(l.channel, "X");
  EXPECT_EQ(l.url, "memq://");
  EXPECT_TRUE(l.invert && l.naming.increment && l.naming.strftime && l.quiet && l.naming.append);
  EXPECT_DOUBLE_EQ(l.split_mb, 0.5);
  EXPECT_DOUBLE_EQ(l.max_unwritten_mb, 3);
  EXPECT_EQ(l.disk_quota, 2'000'000'000);
  EXPECT_EQ(l.flush_interval_ms, 250);
}

TEST(LoggerCli, BadCommandLinesExitTwo) {
  const std::vector<std::vector<const char*>> bad = {
      {"--split-mb", "1", "f"},        // lcm-logger: --split-mb requires -i
      {"-f", "-a", "f"},               // overwrite and append
      {"--split-mb", "0", "-i", "f"},  // not positive
      {"-m", "0", "f"},
      {"--disk-quota", "10", "f"},     // no unit
      {"--disk-quota", "10XB", "f"},
      {"--lean", "0", "f"},
      {"--lean-tail", "2", "f"},       // without --lean
      {"--no-such-flag"},
      {"a", "b"},                      // one FILE at most
      {"--out", "x"},                  // pev-logger's old flags are gone
      {"--rotate-mb", "1"},
  };
  for (const auto& args : bad) {
    LoggerOptions o;
    EXPECT_EQ(Parse(args, &o), 2) << args[0];
  }
  LoggerOptions o;
  EXPECT_EQ(Parse({"--help"}, &o), 0);
}

TEST(DiskSize, LcmLoggersUnits) {
  EXPECT_EQ(ParseDiskSize("10B"), 10);
  EXPECT_EQ(ParseDiskSize("1K"), 1024);
  EXPECT_EQ(ParseDiskSize("1k"), 1024);
  EXPECT_EQ(ParseDiskSize("1KB"), 1000);
  EXPECT_EQ(ParseDiskSize("1Ki"), 1024);
  EXPECT_EQ(ParseDiskSize("1KiB"), 1024);
  EXPECT_EQ(ParseDiskSize("50G"), int64_t{50} << 30);
  EXPECT_EQ(ParseDiskSize("10gb"), 10'000'000'000);
  EXPECT_EQ(ParseDiskSize("0.5 MiB"), int64_t{1} << 19);
  EXPECT_EQ(ParseDiskSize("2TB"), 2'000'000'000'000);
  for (const char* bad : {"", "10", "G", "-1G", "0G", "1KX", "1KBB", "1Q", "1KiBs"})
    EXPECT_FALSE(ParseDiskSize(bad).has_value()) << bad;
}

TEST(DiskSize, FreeBytesOfAnExistingDirectory) {
  EXPECT_GT(FreeDiskBytes("/tmp"), 0);
  EXPECT_EQ(FreeDiskBytes("/proc/no/such/dir"), -1);
}

}  // namespace
}  // namespace pevsched::logger
