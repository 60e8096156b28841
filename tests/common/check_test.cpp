#include "tof/check.h"

#include <string>

#include <gtest/gtest.h>

namespace {

std::string failure_of(void (*f)()) {
  try {
    f();
  } catch (const tof::CheckError& e) {
    return e.what();
  }
  return "";
}

TEST(Check, PassingChecksDoNothing) {
  int evaluated = 0;
  TOF_CHECK(++evaluated == 1) << "never built";
  TOF_CHECK_EQ(2 + 2, 4);
  TOF_CHECK_LT(1.0, 2.0);
  TOF_CHECK_GE(3, 3);
  EXPECT_EQ(evaluated, 1);  // the condition runs exactly once
}

TEST(Check, FailureNamesExpressionOperandsAndPlace) {
  const std::string m = failure_of([] {
    const int bins = 0, expected = 1024;
    TOF_CHECK_EQ(bins, expected) << "histogram of pixel " << 7;
  });
  EXPECT_NE(m.find("check_test.cpp:"), std::string::npos) << m;
  EXPECT_NE(m.find("bins == expected (0 vs 1024)"), std::string::npos) << m;
  EXPECT_NE(m.find("(histogram of pixel 7)"), std::string::npos) << m;
}

TEST(Check, PlainCheckWithoutContext) {
  const std::string m = failure_of([] {
    const bool finite = false;
    TOF_CHECK(finite);
  });
  EXPECT_NE(m.find("check failed: finite"), std::string::npos) << m;
  EXPECT_EQ(m.find('('), std::string::npos) << m;  // no empty context brackets
}

TEST(Check, EveryComparison) {
  EXPECT_FALSE(failure_of([] { TOF_CHECK_NE(1, 1); }).empty());
  EXPECT_FALSE(failure_of([] { TOF_CHECK_LE(2, 1); }).empty());
  EXPECT_FALSE(failure_of([] { TOF_CHECK_GT(1, 1); }).empty());
  EXPECT_FALSE(failure_of([] { TOF_CHECK_GE(0, 1); }).empty());
  EXPECT_FALSE(failure_of([] { TOF_CHECK_LT(1, 1); }).empty());
}

TEST(Check, DebugChecksFollowNdebug) {
  const std::string m = failure_of([] { TOF_DCHECK_EQ(1, 2); });
#ifdef NDEBUG
  EXPECT_TRUE(m.empty()) << m;
#else
  EXPECT_FALSE(m.empty());
#endif
}

}  // namespace
