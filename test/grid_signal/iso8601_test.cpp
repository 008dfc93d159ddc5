// ISO 8601 durations and date-times as OpenADR 3 writes them (src/grid_signal/iso8601.hpp).
#include "grid_signal/iso8601.hpp"

#include <gtest/gtest.h>

#include "support/openadr_events.hpp"

namespace pevsched {
namespace {

double Duration(const std::string& text) {
  double s = -1.0;
  std::string error;
  EXPECT_TRUE(ParseIsoDuration(text, &s, &error)) << text << ": " << error;
  return s;
}

TEST(Iso8601, DurationsInSeconds) {
  EXPECT_EQ(Duration("PT15M"), 900.0);
  EXPECT_EQ(Duration("PT1H"), 3600.0);
  EXPECT_EQ(Duration("P1DT2H"), 86400.0 + 7200.0);
  EXPECT_EQ(Duration("P2W"), 14 * 86400.0);
  EXPECT_EQ(Duration("PT1H30M15S"), 5415.0);
  EXPECT_EQ(Duration("PT0.5H"), 1800.0);
  EXPECT_EQ(Duration("PT0,25H"), 900.0);
  EXPECT_EQ(Duration("P1D"), 86400.0);
  EXPECT_EQ(Duration("P0Y0M0DT2H0M0S"), 7200.0);  // as openleadr-vtn writes PT2H
  EXPECT_EQ(Duration("P0Y0M1DT0H15M0S"), 86400.0 + 900.0);
}

TEST(Iso8601, MalformedDurationsAreRefusedWithTheText) {
  for (const char* bad : {"", "P", "PT", "15M", "PT15", "PTM", "P1H", "PT1D", "PT15M1H", "P1M", "P1Y", "P0Y1M", "P1Y0M",
                          "PT1.5H2M",
                          "PT-5M", "PT15MX", "P1DT", "PT1HT2M", "PT.5H", "PT5.H", "P1W1W"}) {
    double s = 0.0;
    std::string error;
    EXPECT_FALSE(ParseIsoDuration(bad, &s, &error)) << bad << " gave " << s;
    EXPECT_NE(error.find(std::string("'") + bad + "'"), std::string::npos) << error;
  }
}

TEST(Iso8601, DateTimesWithZoneOrOffset) {
  double t = 0.0;
  std::string error;
  ASSERT_TRUE(ParseIsoDateTime("2023-06-05T00:00:00Z", &t, &error)) << error;
  EXPECT_EQ(t, test::kMidnightUtc);
  // `date -u -d 2023-06-05T16:00:00+02:00 +%s` = 1685973600
  ASSERT_TRUE(ParseIsoDateTime("2023-06-05T16:00:00+02:00", &t, &error)) << error;
  EXPECT_EQ(t, 1685973600.0);
  ASSERT_TRUE(ParseIsoDateTime("2023-06-05T13:59:59.5-01:00", &t, &error)) << error;
  EXPECT_EQ(t, test::kMidnightUtc + 15 * 3600 - 0.5);
  EXPECT_EQ(FormatIsoDateTime(1685973600), "2023-06-05T14:00:00Z");
  for (const char* bad : {"2023-06-05", "2023-06-05T00:00:00", "2023-02-30T00:00:00Z", "2023-06-05T24:00:00Z",
                          "2023-06-05T00:00:00+2:00", "2023-06-05T00:00:00Zjunk", "2023-6-05T00:00:00Z"}) {
    EXPECT_FALSE(ParseIsoDateTime(bad, &t, &error)) << bad;
    EXPECT_NE(error.find(bad), std::string::npos) << error;
  }
}

}  // namespace
}  // namespace pevsched
