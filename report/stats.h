// Statistics of the comparison report (rliable-style: intervals, not single numbers).
//
//   Wilson score interval (Wilson 1927) of one run's success rate p^ = k / n over n episodes:
//     centre = (p^ + z^2 / 2n) / (1 + z^2 / n)
//     half   = z / (1 + z^2 / n) * sqrt(p^ (1 - p^) / n + z^2 / 4n^2)
//   Student-t interval of a mean over S seeds:  mean +- t_{0.975, S-1} * s / sqrt(S),
//     s the sample standard deviation (S - 1 in the denominator).
//   Curves over seeds: each seed's series is linearly interpolated onto a common grid (where all
//     seeds have data), then the mean and the t interval are taken at every grid point.
#pragma once

#include <cstdint>
#include <optional>
#include <vector>

namespace wingman::report {

struct Interval {
  double centre = 0;  // the point estimate (p^ for Wilson, the mean for t)
  double lo = 0, hi = 0;
  int n = 0;          // episodes (Wilson) or seeds (t)
};

// Wilson score interval of k successes in n trials at z (1.96: 95 %). Throws
// std::invalid_argument for n < 1 or k outside [0, n].
Interval WilsonInterval(int64_t k, int64_t n, double z = 1.959963984540054);

// The 0.975 quantile of Student's t with `df` degrees of freedom (df >= 1; exact table to 30,
// then the normal value 1.96 plus the first-order correction).
double StudentT975(int df);

// Mean and 95 % t interval of `values` (one per seed). One value: lo = hi = mean.
// Throws std::invalid_argument for an empty vector.
Interval MeanInterval(const std::vector<double>& values);
// MeanInterval of rates (one per seed), its ends clipped to [0, 1]: the t interval of a few
// seeds can reach past either end, a rate cannot.
Interval RateInterval(const std::vector<double>& rates);

// The first x at which y reaches `threshold` (series in x order), or nullopt.
std::optional<double> FirstReach(const std::vector<double>& x, const std::vector<double>& y,
                                 double threshold);

// y(x) by linear interpolation, x clamped to the series' range. x must be sorted, non-empty.
double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at);

struct SeriesXY {
  std::vector<double> x, y;
};

struct Band {
  std::vector<double> x, mean, lo, hi;
  int seeds = 0;
};

// Mean and 95 % t band of several seeds' series on `points` grid points spanning the x range all
// series share. Series with fewer than one point are skipped; empty band when none is left.
Band MeanBand(const std::vector<SeriesXY>& seeds, int points = 60);

}  // namespace wingman::report
