// Statistics of a whitened least-squares problem with the errors-in-variables block structure, at its
// solution, in time linear in the number of samples: the covariance of the shared unknowns, and per noise
// group the residual sum of squares, the redundancy and the Helmert matrix of variance-component estimation.
//
// Structure: the unknowns are one 6-dof block x_i per sample (its true robot pose) and p shared ones y
// (hand-eye transform, target pose, stereo extrinsic); every residual block touches x_i of one sample and y,
// or y only. With J the whitened Jacobian, N = J^T J = [U W; W^T V] (U block diagonal, 6x6 per sample),
// the Schur complement S = V - sum_i W_i^T U_i^-1 W_i gives
//   Cov(y) = S^-1,  and for a row a of sample i:  P_aa = J_a N^-1 J_a^T = Jx_a U_i^-1 Jx_a^T + G_a S^-1 G_a^T,
//   G_a = Jy_a - Jx_a U_i^-1 W_i,
// so that a group's redundancy (its share of the trace of R = I - J N^-1 J^T, Foerstner 1979) is
// r_g = n_g - sum_{a in g} P_aa, accumulated per sample from 6x6 and 6xp blocks: no (6N x 6N) matrix is ever
// formed. The Helmert matrix F_gh = tr(R D_g R D_h) (D_g selecting the rows of group g) follows the same way:
//   F_gh = delta_gh (n_g - 2 sum_{a in g} P_aa) + tr(S^-1 A_g S^-1 A_h)
//          + sum_i [tr(U_i^-1 M_ig U_i^-1 M_ih) + 2 tr(U_i^-1 C_ih S^-1 C_ig^T)]
// with A_g = sum_{a in g} G_a^T G_a, M_ig = sum_{a in g, sample i} Jx_a^T Jx_a, C_ig = sum Jx_a^T G_a.
// 2 F^-1 is the covariance of the estimated variance factors (Gaussian noise), which says how well each
// group's sigma is determined and which groups the data cannot tell apart (Foerstner, "Ein Verfahren zur
// Schaetzung von Varianz- und Kovarianzkomponenten", Allgemeine Vermessungs-Nachrichten, 1979; Koch,
// "Parameter Estimation and Hypothesis Testing in Linear Models", Springer, 1999, on variance components).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <vector>

namespace handeye_ata {
namespace vce {

/// The most rows of one block and the most shared parameters (hand-eye, target, extrinsic: 18; the two cameras'
/// focal lengths, principal points and radial terms: 12): fixed upper bounds keep every block and product off
/// the heap.
constexpr int kMaxBlockRows = 6;
constexpr int kMaxShared = 30;

/// One residual block at the solution, whitened (and multiplied by the square root of the robust loss'
/// weight): residuals, Jacobian on the sample's own 6-dof block (no columns for a shared-only block) and
/// on the p shared parameters, and each row's group (negative: a prior of fixed weight, in no group).
struct Block {
  Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBlockRows, 1> r;
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxBlockRows, 6> Jx;  // rows x 6 or x 0
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxBlockRows, kMaxShared> Jy;  // rows x p
  Eigen::Matrix<int, Eigen::Dynamic, 1, 0, kMaxBlockRows, 1> group;
};

/// Fills the blocks of sample i (0 <= i < samples), or the shared-only blocks for i == -1. Called twice per
/// sample, so that nothing per sample has to be kept.
using BlocksOf = std::function<void(int sample, std::vector<Block>* blocks)>;

struct Statistics {
  bool defined = false;        // every U_i and S positive definite
  Eigen::MatrixXd covariance;  // p x p: S^-1
  std::vector<int> rows;       // per group
  std::vector<double> sum_squares;
  std::vector<double> redundancy;
  Eigen::MatrixXd helmert;  // groups x groups, when asked for
};

/// The Gauss-Newton step of the same whitened problem, -(J^T J)^-1 J^T r, by the same Schur complement:
/// S dy = -g_y + sum_i W_i^T U_i^-1 g_xi, dx_i = U_i^-1 (-g_xi - W_i dy) (g = J^T r). It lets the variance
/// components move the solution with each new set of weights without another solver run.
struct Step {
  Eigen::VectorXd dy;                           // p
  std::vector<Eigen::Matrix<double, 6, 1>> dx;  // per sample
  std::vector<double> sum_squares;              // per group, of the residuals after the step (r + J d, linearised)
};

/// `step` (optional) receives the Gauss-Newton step.
Statistics compute(int samples, int shared_parameters, int groups, const BlocksOf& blocks, bool helmert,
                   Step* step = nullptr);

}  // namespace vce
}  // namespace handeye_ata
