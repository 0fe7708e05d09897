#include "report/stats.h"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

namespace wingman::report {

Interval WilsonInterval(int64_t k, int64_t n, double z) {
  if (n < 1 || k < 0 || k > n) {
    throw std::invalid_argument("WilsonInterval: need 0 <= k <= n and n >= 1, got k = " +
                                std::to_string(k) + ", n = " + std::to_string(n));
  }
  const double nn = static_cast<double>(n), p = static_cast<double>(k) / nn, z2 = z * z;
  const double denom = 1.0 + z2 / nn;
  const double centre = (p + z2 / (2 * nn)) / denom;
  const double half = z / denom * std::sqrt(p * (1 - p) / nn + z2 / (4 * nn * nn));
  return {p, std::max(0.0, centre - half), std::min(1.0, centre + half), static_cast<int>(n)};
}

double StudentT975(int df) {
  static const double kTable[] = {0,      12.7062, 4.3027, 3.1824, 2.7764, 2.5706, 2.4469,
                                  2.3646, 2.3060,  2.2622, 2.2281, 2.2010, 2.1788, 2.1604,
                                  2.1448, 2.1314,  2.1199, 2.1098, 2.1009, 2.0930, 2.0860,
                                  2.0796, 2.0739,  2.0687, 2.0639, 2.0595, 2.0555, 2.0518,
                                  2.0484, 2.0452,  2.0423};
  if (df < 1) throw std::invalid_argument("StudentT975: df must be >= 1, got " + std::to_string(df));
  if (df <= 30) return kTable[df];
  const double z = 1.959963984540054;
  return z + (z * z * z + z) / (4.0 * df);  // Cornish-Fisher first term
}

Interval MeanInterval(const std::vector<double>& values) {
  if (values.empty()) throw std::invalid_argument("MeanInterval: no values");
  const int n = static_cast<int>(values.size());
  double mean = 0;
  for (double v : values) mean += v;
  mean /= n;
  if (n == 1) return {mean, mean, mean, 1};
  double ss = 0;
  for (double v : values) ss += (v - mean) * (v - mean);
  const double sd = std::sqrt(ss / (n - 1));
  const double half = StudentT975(n - 1) * sd / std::sqrt(static_cast<double>(n));
  return {mean, mean - half, mean + half, n};
}

Interval RateInterval(const std::vector<double>& rates) {
  Interval i = MeanInterval(rates);
  i.lo = std::max(0.0, i.lo);
  i.hi = std::min(1.0, i.hi);
  return i;
}

std::optional<double> FirstReach(const std::vector<double>& x, const std::vector<double>& y,
                                 double threshold) {
  for (size_t i = 0; i < x.size() && i < y.size(); ++i) {
    if (y[i] >= threshold) return x[i];
  }
  return std::nullopt;
}

double Interpolate(const std::vector<double>& x, const std::vector<double>& y, double at) {
  if (x.empty() || x.size() != y.size()) throw std::invalid_argument("Interpolate: bad series");
  if (at <= x.front()) return y.front();
  if (at >= x.back()) return y.back();
  const size_t i = std::upper_bound(x.begin(), x.end(), at) - x.begin();  // x[i-1] <= at < x[i]
  const double span = x[i] - x[i - 1];
  if (span <= 0) return y[i];
  const double w = (at - x[i - 1]) / span;
  return y[i - 1] * (1 - w) + y[i] * w;
}

Band MeanBand(const std::vector<SeriesXY>& seeds, int points) {
  Band band;
  double lo = -INFINITY, hi = INFINITY;
  std::vector<const SeriesXY*> used;
  for (const SeriesXY& s : seeds) {
    if (s.x.empty() || s.x.size() != s.y.size()) continue;
    used.push_back(&s);
    lo = std::max(lo, s.x.front());
    hi = std::min(hi, s.x.back());
  }
  if (used.empty()) return band;
  if (hi < lo) hi = lo;  // disjoint ranges: a single grid point
  band.seeds = static_cast<int>(used.size());
  const int n = hi > lo ? std::max(2, points) : 1;
  for (int i = 0; i < n; ++i) {
    const double at = n == 1 ? lo : lo + (hi - lo) * i / (n - 1);
    std::vector<double> ys;
    for (const SeriesXY* s : used) ys.push_back(Interpolate(s->x, s->y, at));
    const Interval m = MeanInterval(ys);
    band.x.push_back(at);
    band.mean.push_back(m.centre);
    band.lo.push_back(m.lo);
    band.hi.push_back(m.hi);
  }
  return band;
}

}  // namespace wingman::report
