// The report's statistics against values computed by hand (formulas in report/stats.h).
#include <gtest/gtest.h>

#include <cmath>

#include "report/stats.h"

namespace wingman::report {
namespace {

TEST(WilsonInterval, ThesisResult) {
  // 749 / 1000, z = 1.96: centre (0.749 + 1.9208e-3) / 1.0038415 = 0.75105, half 0.02684.
  const Interval i = WilsonInterval(749, 1000);
  EXPECT_DOUBLE_EQ(i.centre, 0.749);
  EXPECT_NEAR(i.lo, 0.72121, 1e-5);
  EXPECT_NEAR(i.hi, 0.77489, 1e-5);
  EXPECT_EQ(i.n, 1000);
}

TEST(WilsonInterval, NoSuccessHasANonZeroUpperBound) {
  // k = 0: the interval is [0, z^2 / (n + z^2)] = [0, 3.8415 / 13.8415].
  const Interval i = WilsonInterval(0, 10);
  EXPECT_DOUBLE_EQ(i.lo, 0.0);
  EXPECT_NEAR(i.hi, 0.27753, 1e-5);
  const Interval all = WilsonInterval(10, 10);
  EXPECT_NEAR(all.lo, 1.0 - 0.27753, 1e-5);
  EXPECT_DOUBLE_EQ(all.hi, 1.0);
}

TEST(WilsonInterval, SmallSample) {
  const Interval i = WilsonInterval(3, 7);
  EXPECT_NEAR(i.lo, 0.15822, 1e-5);
  EXPECT_NEAR(i.hi, 0.74954, 1e-5);
}

TEST(WilsonInterval, RejectsBadCounts) {
  EXPECT_THROW(WilsonInterval(1, 0), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(11, 10), std::invalid_argument);
  EXPECT_THROW(WilsonInterval(-1, 10), std::invalid_argument);
}

TEST(MeanInterval, ThreeSeeds) {
  // {0.8, 0.9, 1.0}: mean 0.9, s = 0.1, t_{0.975,2} = 4.3027, half = 4.3027 * 0.1 / sqrt(3) = 0.24841.
  const Interval i = MeanInterval({0.8, 0.9, 1.0});
  EXPECT_NEAR(i.centre, 0.9, 1e-12);
  EXPECT_NEAR(i.lo, 0.9 - 0.24841, 1e-5);
  EXPECT_NEAR(i.hi, 0.9 + 0.24841, 1e-5);
  EXPECT_EQ(i.n, 3);
}

TEST(MeanInterval, FiveSeedsAndOne) {
  // {1, 2, 3, 4, 5}: mean 3, s = sqrt(2.5) = 1.5811, t_{0.975,4} = 2.7764, half = 1.9632.
  const Interval i = MeanInterval({1, 2, 3, 4, 5});
  EXPECT_NEAR(i.lo, 3 - 1.96318, 1e-4);
  EXPECT_NEAR(i.hi, 3 + 1.96318, 1e-4);
  const Interval one = MeanInterval({0.7});
  EXPECT_DOUBLE_EQ(one.lo, 0.7);
  EXPECT_DOUBLE_EQ(one.hi, 0.7);
  EXPECT_THROW(MeanInterval({}), std::invalid_argument);
}

TEST(RateInterval, ClipsTheTIntervalToZeroOne) {
  // {0, 1, 1}: mean 2/3, s = 0.57735, t_{0.975,2} = 4.3027, half = 1.4343: [-0.77, 2.10] unclipped.
  const Interval i = RateInterval({0.0, 1.0, 1.0});
  EXPECT_NEAR(i.centre, 2.0 / 3.0, 1e-12);
  EXPECT_DOUBLE_EQ(i.lo, 0.0);
  EXPECT_DOUBLE_EQ(i.hi, 1.0);
  // Inside [0, 1] it is MeanInterval's.
  const Interval m = MeanInterval({0.8, 0.9, 1.0}), r = RateInterval({0.8, 0.9, 1.0});
  EXPECT_DOUBLE_EQ(r.lo, m.lo);
  EXPECT_DOUBLE_EQ(r.hi, 1.0);
  EXPECT_LT(m.hi, 1.2);
  EXPECT_GT(m.hi, 1.0);
}

TEST(StudentT, TableAndLargeDf) {
  EXPECT_NEAR(StudentT975(1), 12.7062, 1e-4);
  EXPECT_NEAR(StudentT975(10), 2.2281, 1e-4);
  EXPECT_NEAR(StudentT975(60), 2.0003, 2e-3);  // exact 2.0003
  EXPECT_NEAR(StudentT975(1000), 1.9623, 1e-3);
  EXPECT_THROW(StudentT975(0), std::invalid_argument);
}

TEST(FirstReach, FindsTheFirstCrossing) {
  const std::vector<double> x = {0, 10, 20, 30}, y = {0.1, 0.95, 0.5, 0.99};
  EXPECT_EQ(FirstReach(x, y, 0.9), 10.0);
  EXPECT_FALSE(FirstReach(x, y, 0.999).has_value());
}

TEST(MeanBand, InterpolatesOntoTheSharedRange) {
  // Seed a: y = x / 10 on [0, 10]; seed b: 0.2 + 0.06 x on [0, 20]. Shared range [0, 10].
  const SeriesXY a{{0, 10}, {0, 1}}, b{{0, 10, 20}, {0.2, 0.8, 1.4}};
  const Band band = MeanBand({a, b}, 3);
  ASSERT_EQ(band.x.size(), 3u);
  EXPECT_DOUBLE_EQ(band.x[1], 5.0);
  EXPECT_NEAR(band.mean[1], 0.5, 1e-12);  // (0.5 + 0.5) / 2
  EXPECT_NEAR(band.mean[0], 0.1, 1e-12);  // (0 + 0.2) / 2
  // At x = 0: s = sqrt(0.02) = 0.14142, half = 12.7062 * 0.14142 / sqrt(2) = 1.27062.
  EXPECT_NEAR(band.hi[0], 0.1 + 1.27062, 1e-4);
  EXPECT_EQ(band.seeds, 2);
  EXPECT_TRUE(MeanBand({}).x.empty());
}

}  // namespace
}  // namespace wingman::report
