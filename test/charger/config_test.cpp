// The ocpp: section (src/charger/charger_config.*): every bad value is a ConfigError naming its
// key and line; profile 1 only on loopback or with the flag; --describe never prints the password.
#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

#include "charger/charger_config.hpp"
#include "config/config_error.hpp"
#include "support/scratch.hpp"

namespace pevsched::charger {
namespace {

class ChargerConfigTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = testing::Scratch("ocpp_config");
    std::ofstream(dir_ / "pw") << "sixteen-chars-pw-123\n";
    std::ofstream(dir_ / "short") << "too-short\n";
  }
  void TearDown() override { std::filesystem::remove_all(dir_); }

  // Loads `ocpp:` with the base keys and `extra` lines (later keys of the same name are the
  // test's: YAML would refuse duplicates, so the base leaves out what `extra` sets).
  OcppConfig Load(const std::string& extra, bool flag = false) {
    std::string text = "ocpp:\n  charge_point_id: CP1\n  safe_share_kw: 3.7\n" + extra;
    if (extra.find("port:") == std::string::npos) text += "  port: 9000\n";
    if (extra.find("password_file:") == std::string::npos) text += "  password_file: pw\n";
    if (extra.find("security_profile:") == std::string::npos) text += "  security_profile: 1\n";
    std::ofstream(dir_ / "c.yaml") << text;
    return LoadOcppConfig(ConfigNode::Load((dir_ / "c.yaml").string(), {}), flag);
  }

  // The ConfigError `extra` raises: its key and line.
  std::pair<std::string, int> Error(const std::string& extra) {
    try {
      Load(extra);
    } catch (const ConfigError& e) {
      return {e.key(), e.line()};
    }
    return {"", 0};
  }

  std::filesystem::path dir_;
};

TEST_F(ChargerConfigTest, EachBadValueNamesItsKeyAndLine) {
  EXPECT_EQ(Error("  port: 70000\n"), std::make_pair(std::string("ocpp.port"), 4));
  EXPECT_EQ(Error("  rate_unit: kW\n").first, "ocpp.rate_unit");
  EXPECT_EQ(Error("  phases: 2\n").first, "ocpp.phases");
  EXPECT_EQ(Error("  max_periods: 0\n").first, "ocpp.max_periods");
  EXPECT_EQ(Error("  listen_address: not-an-address\n").first, "ocpp.listen_address");
  EXPECT_EQ(Error("  charge_point_id2: x\n").first, "ocpp.charge_point_id2");  // unknown key
  EXPECT_EQ(Error("  password_file: short\n").first, "ocpp.password_file");   // 9 characters
  EXPECT_EQ(Error("  password_file: missing\n").first, "ocpp.password_file");
  EXPECT_EQ(Error("  security_profile: 3\n").first, "ocpp.security_profile");
  EXPECT_EQ(Error("  security_profile: 2\n").first, "ocpp.tls_cert_file");  // profile 2 needs its PEM files
}

TEST_F(ChargerConfigTest, ProfileOneOnlyOnLoopbackOrWithTheFlag) {
  EXPECT_EQ(Load("  listen_address: 127.0.0.1\n").security_profile, 1);
  EXPECT_EQ(Load("  listen_address: ::1\n").security_profile, 1);
  EXPECT_EQ(Error("  listen_address: 0.0.0.0\n").first, "ocpp.security_profile");
  EXPECT_TRUE(Load("  listen_address: 0.0.0.0\n", true).allow_insecure);
  EXPECT_TRUE(Load("  listen_address: 0.0.0.0\n  allow_insecure: true\n").allow_insecure);
}

TEST_F(ChargerConfigTest, DescribeShowsTheUrlAndHidesThePassword) {
  const OcppConfig c = Load("");
  const std::string text = Describe(c).dump();
  EXPECT_EQ(c.password, "sixteen-chars-pw-123");
  EXPECT_EQ(text.find(c.password), std::string::npos);
  EXPECT_EQ(Describe(c)["url"], "ws://127.0.0.1:9000/CP1");
  EXPECT_EQ(Describe(c)["password_length"], 20);
}

}  // namespace
}  // namespace pevsched::charger
