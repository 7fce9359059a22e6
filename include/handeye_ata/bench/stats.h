// Statistics of the benchmark tables: Eqs. 27-29 errors summarised as mean, median and standard deviation,
// plus the mean and standard deviation after Grubbs' outlier test (the paper's toolbox removes outliers
// that way before plotting mean and std).
#pragma once

#include <vector>

namespace handeye_ata {
namespace bench {

struct Summary {
  int count = 0;     // values summarised
  int failures = 0;  // runs that gave no answer (not in the values)
  double mean = 0.0, median = 0.0, std = 0.0;
  double mean_grubbs = 0.0, std_grubbs = 0.0;  // after Grubbs' test
  int grubbs_removed = 0;
};

/// Two-sided Grubbs' test at significance alpha, repeated until nothing more is removed.
std::vector<double> grubbsFilter(std::vector<double> values, double alpha = 0.05);

Summary summarise(const std::vector<double>& values, int failures = 0);

}  // namespace bench
}  // namespace handeye_ata
