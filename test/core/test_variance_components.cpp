// The block-structured statistics of src/solvers/variance_components.cpp against the same quantities formed
// densely (J N^-1 J^T) on a small random problem.
#include <gtest/gtest.h>

#include <Eigen/Dense>
#include <random>

#include "handeye_ata/solvers/variance_components.h"

using namespace handeye_ata;

namespace {

struct RandomProblem {
  int samples = 5, p = 12, groups = 3;
  std::vector<std::vector<vce::Block>> per_sample;
  std::vector<vce::Block> shared;
};

vce::Block randomBlock(std::mt19937_64& rng, int rows, bool has_x, bool has_y, int p, const std::vector<int>& groups) {
  std::normal_distribution<double> n(0.0, 1.0);
  vce::Block b;
  b.r = Eigen::VectorXd::NullaryExpr(rows, [&]() { return n(rng); });
  b.Jx = has_x ? Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(rows, 6, [&]() { return n(rng); }))
               : Eigen::MatrixXd(rows, 0);
  b.Jy = has_y ? Eigen::MatrixXd(Eigen::MatrixXd::NullaryExpr(rows, p, [&]() { return n(rng); }))
               : Eigen::MatrixXd(Eigen::MatrixXd::Zero(rows, p));
  b.group = Eigen::Map<const Eigen::VectorXi>(groups.data(), static_cast<int>(groups.size()));
  return b;
}

RandomProblem randomProblem(uint64_t seed) {
  std::mt19937_64 rng(seed);
  RandomProblem rp;
  rp.per_sample.resize(static_cast<size_t>(rp.samples));
  for (auto& blocks : rp.per_sample) {
    blocks.push_back(randomBlock(rng, 6, true, false, rp.p, {0, 0, 0, 1, 1, 1}));  // a robot pose term
    blocks.push_back(randomBlock(rng, 6, true, true, rp.p, {2, 2, 2, 1, 1, 1}));   // a camera term
    blocks.push_back(randomBlock(rng, 2, true, true, rp.p, {2, 0}));
  }
  rp.shared.push_back(randomBlock(rng, 6, false, true, rp.p, {0, 0, 2, 2, 1, 1}));  // a prior
  return rp;
}

}  // namespace

TEST(VarianceComponents, BlockStatisticsEqualTheDenseOnes) {
  for (uint64_t seed : {1, 2, 3}) {
    const RandomProblem rp = randomProblem(seed);
    const int n = 6 * rp.samples + rp.p;
    std::vector<Eigen::RowVectorXd> rows;
    std::vector<int> group;
    std::vector<double> r;
    auto append = [&](const vce::Block& b, int sample) {
      for (int a = 0; a < b.r.size(); ++a) {
        Eigen::RowVectorXd row = Eigen::RowVectorXd::Zero(n);
        if (sample >= 0) row.segment(6 * sample, 6) = b.Jx.row(a);
        row.tail(rp.p) = b.Jy.row(a);
        rows.push_back(row);
        group.push_back(b.group(a));
        r.push_back(b.r(a));
      }
    };
    for (int i = 0; i < rp.samples; ++i)
      for (const auto& b : rp.per_sample[static_cast<size_t>(i)]) append(b, i);
    for (const auto& b : rp.shared) append(b, -1);
    Eigen::MatrixXd J(static_cast<int>(rows.size()), n);
    for (size_t a = 0; a < rows.size(); ++a) J.row(static_cast<int>(a)) = rows[a];
    const Eigen::MatrixXd Ninv = (J.transpose() * J).inverse();
    const Eigen::MatrixXd R = Eigen::MatrixXd::Identity(J.rows(), J.rows()) - J * Ninv * J.transpose();

    const vce::Statistics st = vce::compute(
        rp.samples, rp.p, rp.groups,
        [&](int i, std::vector<vce::Block>* out) {
          const auto& src = i < 0 ? rp.shared : rp.per_sample[static_cast<size_t>(i)];
          out->insert(out->end(), src.begin(), src.end());
        },
        true);
    ASSERT_TRUE(st.defined);
    EXPECT_LT((st.covariance - Ninv.bottomRightCorner(rp.p, rp.p)).cwiseAbs().maxCoeff(),
              1e-9 * Ninv.cwiseAbs().maxCoeff());
    for (int g = 0; g < rp.groups; ++g) {
      double red = 0.0, ss = 0.0;
      int count = 0;
      for (size_t a = 0; a < group.size(); ++a) {
        if (group[a] != g) continue;
        red += R(static_cast<int>(a), static_cast<int>(a));
        ss += r[a] * r[a];
        ++count;
      }
      EXPECT_EQ(st.rows[static_cast<size_t>(g)], count);
      EXPECT_NEAR(st.redundancy[static_cast<size_t>(g)], red, 1e-9);
      EXPECT_NEAR(st.sum_squares[static_cast<size_t>(g)], ss, 1e-9);
      for (int h = 0; h < rp.groups; ++h) {
        double f = 0.0;
        for (size_t a = 0; a < group.size(); ++a)
          for (size_t b = 0; b < group.size(); ++b)
            if (group[a] == g && group[b] == h)
              f += R(static_cast<int>(a), static_cast<int>(b)) * R(static_cast<int>(a), static_cast<int>(b));
        EXPECT_NEAR(st.helmert(g, h), f, 1e-8) << g << " " << h;
      }
    }
    double total = 0.0;
    for (double x : st.redundancy) total += x;
    EXPECT_NEAR(total, static_cast<double>(J.rows() - n), 1e-9);
  }
}

TEST(VarianceComponents, ARankDeficientProblemIsReportedUndefined) {
  RandomProblem rp = randomProblem(4);
  for (auto& blocks : rp.per_sample)
    for (auto& b : blocks) b.Jy.col(3).setZero();
  for (auto& b : rp.shared) b.Jy.col(3).setZero();
  const vce::Statistics st = vce::compute(
      rp.samples, rp.p, rp.groups,
      [&](int i, std::vector<vce::Block>* out) {
        const auto& src = i < 0 ? rp.shared : rp.per_sample[static_cast<size_t>(i)];
        out->insert(out->end(), src.begin(), src.end());
      },
      false);
  EXPECT_FALSE(st.defined);
}
