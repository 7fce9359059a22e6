#include "handeye_ata/bench/stats.h"

#include <algorithm>
#include <boost/math/distributions/students_t.hpp>
#include <cmath>
#include <numeric>

#include "handeye_ata/core/se3.h"

namespace handeye_ata {
namespace bench {

namespace {
void meanStd(const std::vector<double>& v, double* mean, double* std) {
  if (v.empty()) return;
  *mean = std::accumulate(v.begin(), v.end(), 0.0) / v.size();
  double s = 0.0;
  for (double x : v) s += (x - *mean) * (x - *mean);
  *std = v.size() > 1 ? std::sqrt(s / (v.size() - 1)) : 0.0;
}
}  // namespace

std::vector<double> grubbsFilter(std::vector<double> v, double alpha) {
  while (v.size() > 2) {
    double mean = 0, std = 0;
    meanStd(v, &mean, &std);
    if (!(std > 0.0)) break;
    const auto worst = std::max_element(v.begin(), v.end(),
                                        [&](double a, double b) { return std::abs(a - mean) < std::abs(b - mean); });
    const double n = static_cast<double>(v.size());
    const double G = std::abs(*worst - mean) / std;
    const boost::math::students_t t_dist(n - 2.0);
    const double t = boost::math::quantile(boost::math::complement(t_dist, alpha / (2.0 * n)));
    const double critical = (n - 1.0) / std::sqrt(n) * std::sqrt(t * t / (n - 2.0 + t * t));
    if (G <= critical) break;
    v.erase(worst);
  }
  return v;
}

Summary summarise(const std::vector<double>& values, int failures) {
  Summary s;
  s.count = static_cast<int>(values.size());
  s.failures = failures;
  if (values.empty()) return s;
  meanStd(values, &s.mean, &s.std);
  s.median = median(values);
  const std::vector<double> kept = grubbsFilter(values);
  meanStd(kept, &s.mean_grubbs, &s.std_grubbs);
  s.grubbs_removed = static_cast<int>(values.size() - kept.size());
  return s;
}

}  // namespace bench
}  // namespace handeye_ata
