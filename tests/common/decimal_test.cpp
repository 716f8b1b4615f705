#include "common/decimal.h"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace swarmgrid {
namespace {

TEST(Decimal, ParsesAndPrintsShortest) {
  EXPECT_EQ(Decimal::parse("-0.9").str(), "-0.9");
  EXPECT_EQ(Decimal::parse("1.50").str(), "1.5");
  EXPECT_EQ(Decimal::parse("1.0").str(), "1");
  EXPECT_EQ(Decimal::parse("-0.0").str(), "0");
  EXPECT_EQ(Decimal::parse("0.05").str(), "0.05");
  EXPECT_EQ(Decimal::parse("2e-3").str(), "0.002");
  EXPECT_EQ(Decimal::parse("+1E2").str(), "100");
  EXPECT_EQ(Decimal::parse("450").str(), "450");
  EXPECT_EQ(Decimal::parse(".5").str(), "0.5");
}

TEST(Decimal, RejectsGarbage) {
  for (const char* bad : {"", "-", "abc", "1.2.3", "1e", "0x10", "1,5", "nan", "1 "}) {
    EXPECT_THROW(Decimal::parse(bad), std::invalid_argument) << bad;
  }
  EXPECT_THROW(Decimal::parse("1234567890123456789012"), std::invalid_argument);
}

TEST(Decimal, FromDoubleRecoversWhatWasWritten) {
  EXPECT_EQ(Decimal::from_double(0.1).str(), "0.1");
  EXPECT_EQ(Decimal::from_double(-0.7).str(), "-0.7");
  EXPECT_EQ(Decimal::from_double(1e-5).str(), "0.00001");
  EXPECT_EQ(Decimal::from_double(450.0).str(), "450");
  EXPECT_EQ(Decimal::from_double(0.1 + 0.2).str(), "0.30000000000000004");  // honest about it
  EXPECT_THROW(Decimal::from_double(1.0 / 0.0), std::invalid_argument);
}

TEST(Decimal, MinusOneToOneByTenthsGivesExactly21Values) {
  const Decimal from = Decimal::parse("-1.0"), to = Decimal::parse("1.0"),
                step = Decimal::parse("0.1");
  std::vector<std::string> printed;
  for (int64_t k = 0;; ++k) {
    const Decimal v = from + step.times(k);
    if (v > to) break;
    printed.push_back(v.str());
  }
  const std::vector<std::string> expected = {"-1",   "-0.9", "-0.8", "-0.7", "-0.6", "-0.5", "-0.4",
                                             "-0.3", "-0.2", "-0.1", "0",    "0.1",  "0.2",  "0.3",
                                             "0.4",  "0.5",  "0.6",  "0.7",  "0.8",  "0.9",  "1"};
  EXPECT_EQ(printed, expected);
  // And the doubles are the ones a C++ literal gives (not accumulated float error).
  EXPECT_EQ(Decimal::parse("0.3").to_double(), 0.3);
  EXPECT_EQ((from + step.times(13)).to_double(), 0.3);
  EXPECT_EQ((from + step.times(1)).to_double(), -0.9);
}

TEST(Decimal, ComparesExactlyAcrossScales) {
  EXPECT_EQ(Decimal::parse("0.5"), Decimal::parse("0.50"));
  EXPECT_LT(Decimal::parse("0.49999"), Decimal::parse("0.5"));
  EXPECT_GT(Decimal::parse("-0.1"), Decimal::parse("-0.11"));
  EXPECT_LT(Decimal::parse("-3"), Decimal::parse("0.000001"));
  EXPECT_EQ(Decimal::parse("0.1") + Decimal::parse("0.2"), Decimal::parse("0.3"));
  EXPECT_EQ((Decimal::parse("1") - Decimal::parse("0.25")).str(), "0.75");
}

TEST(Decimal, Integers) {
  EXPECT_TRUE(Decimal::parse("3.0").is_integer());
  EXPECT_EQ(Decimal::parse("3.0").to_int(), 3);
  EXPECT_FALSE(Decimal::parse("2.5").is_integer());
  EXPECT_THROW(Decimal::parse("2.5").to_int(), std::invalid_argument);
}

}  // namespace
}  // namespace swarmgrid
