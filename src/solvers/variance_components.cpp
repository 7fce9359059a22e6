#include "handeye_ata/solvers/variance_components.h"

#include <Eigen/Cholesky>

namespace handeye_ata {
namespace vce {

namespace {

using Matrix6 = Eigen::Matrix<double, 6, 6>;
using Matrix6P = Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kMaxShared>;
using MatrixPP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, 0, kMaxShared, kMaxShared>;
using RowsP = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor, kMaxBlockRows, kMaxShared>;

using Vector6 = Eigen::Matrix<double, 6, 1>;

// U_i = sum Jx^T Jx, W_i = sum Jx^T Jy and g_xi = sum Jx^T r of one sample's blocks.
void sampleNormals(const std::vector<Block>& blocks, int p, Matrix6* U, Matrix6P* W, Vector6* gx) {
  U->setZero();
  W->setZero(6, p);
  gx->setZero();
  for (const Block& b : blocks) {
    if (b.Jx.cols() == 0) continue;
    U->noalias() += b.Jx.transpose() * b.Jx;
    W->noalias() += b.Jx.transpose() * b.Jy;
    gx->noalias() += b.Jx.transpose() * b.r;
  }
}

double traceOfProduct(const Matrix6P& A, const Matrix6P& B) {  // tr(A B^T)
  return (A.array() * B.array()).sum();
}

}  // namespace

Statistics compute(int samples, int p, int groups, const BlocksOf& blocks_of, bool helmert, Step* step) {
  Statistics st;
  st.rows.assign(groups, 0);
  st.sum_squares.assign(groups, 0.0);
  st.redundancy.assign(groups, 0.0);
  if (p > kMaxShared) return st;
  std::vector<Block> blocks;
  Matrix6 U;
  Matrix6P W;
  Vector6 gx;

  // Pass 1: the Schur complement of the sample blocks, and the reduced gradient.
  Eigen::MatrixXd S = Eigen::MatrixXd::Zero(p, p);
  Eigen::VectorXd g_reduced = Eigen::VectorXd::Zero(p);
  for (int i = -1; i < samples; ++i) {
    blocks.clear();
    blocks_of(i, &blocks);
    for (const Block& b : blocks) {
      S.noalias() += b.Jy.transpose() * b.Jy;
      g_reduced.noalias() += b.Jy.transpose() * b.r;
    }
    if (i < 0) continue;
    sampleNormals(blocks, p, &U, &W, &gx);
    const Eigen::LLT<Matrix6> llt(U);
    if (llt.info() != Eigen::Success) return st;
    S.noalias() -= W.transpose() * llt.solve(W);
    g_reduced.noalias() -= W.transpose() * llt.solve(gx);
  }
  const Eigen::LLT<Eigen::MatrixXd> s_llt(S);
  if (s_llt.info() != Eigen::Success) return st;
  st.covariance = s_llt.solve(Eigen::MatrixXd::Identity(p, p));
  const Eigen::MatrixXd& Si = st.covariance;
  if (step) {
    step->dy = -(Si * g_reduced);
    step->dx.assign(static_cast<size_t>(samples), Vector6::Zero());
    step->sum_squares.assign(static_cast<size_t>(groups), 0.0);
  }

  // Pass 2: per group, sum_a P_aa = sum_i tr(U_i^-1 M_ig) + tr(S^-1 A_g), and the Helmert terms.
  const MatrixPP Sf = Si;
  std::vector<MatrixPP> A(groups, MatrixPP::Zero(p, p));
  std::vector<double> trace_P(groups, 0.0);
  if (helmert) st.helmert = Eigen::MatrixXd::Zero(groups, groups);
  std::vector<Matrix6> M(groups), X(groups);
  std::vector<Matrix6P> C(groups), Y(groups), Z(groups);
  std::vector<bool> touched(groups);
  RowsP G;
  for (int i = -1; i < samples; ++i) {
    blocks.clear();
    blocks_of(i, &blocks);
    Matrix6 Ui = Matrix6::Zero();
    Matrix6P UiW = Matrix6P::Zero(6, p);
    if (i >= 0) {
      sampleNormals(blocks, p, &U, &W, &gx);
      Ui = U.llt().solve(Matrix6::Identity());
      UiW = Ui * W;
      if (step) step->dx[static_cast<size_t>(i)] = -(Ui * (gx + W * step->dy));
    }
    std::fill(touched.begin(), touched.end(), false);
    for (const Block& b : blocks) {
      const bool has_x = b.Jx.cols() > 0;
      if (has_x) {
        G.noalias() = b.Jy - b.Jx * UiW;
      } else {
        G = b.Jy;
      }
      if (step) {
        Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBlockRows, 1> after = b.r + b.Jy * step->dy;
        if (has_x) after.noalias() += b.Jx * step->dx[static_cast<size_t>(i)];
        for (int a = 0; a < after.size(); ++a)
          step->sum_squares[static_cast<size_t>(b.group(a))] += after(a) * after(a);
      }
      for (int a = 0; a < b.r.size(); ++a) {
        const int g = b.group(a);
        ++st.rows[g];
        st.sum_squares[g] += b.r(a) * b.r(a);
        A[g].noalias() += G.row(a).transpose() * G.row(a);
        if (!has_x) continue;
        if (!touched[g]) {
          touched[g] = true;
          M[g].setZero();
          C[g].setZero(6, p);
        }
        M[g].noalias() += b.Jx.row(a).transpose() * b.Jx.row(a);
        C[g].noalias() += b.Jx.row(a).transpose() * G.row(a);
      }
    }
    if (i < 0) continue;
    for (int g = 0; g < groups; ++g) {
      if (!touched[g]) continue;
      X[g] = Ui * M[g];
      trace_P[g] += X[g].trace();
      if (helmert) {
        Y[g].noalias() = Ui * C[g];
        Z[g].noalias() = C[g] * Sf;
      }
    }
    if (!helmert) continue;
    for (int g = 0; g < groups; ++g) {
      if (!touched[g]) continue;
      for (int h = 0; h < groups; ++h) {
        if (!touched[h]) continue;
        // tr(X_g X_h) = sum of X_g .* X_h^T
        st.helmert(g, h) += (X[g].array() * X[h].transpose().array()).sum() + 2.0 * traceOfProduct(Y[h], Z[g]);
      }
    }
  }
  std::vector<MatrixPP> SA(groups);
  for (int g = 0; g < groups; ++g) {
    SA[g].noalias() = Sf * A[g];
    trace_P[g] += SA[g].trace();
    st.redundancy[g] = st.rows[g] - trace_P[g];
  }
  if (helmert) {
    for (int g = 0; g < groups; ++g) {
      if (st.rows[g] == 0) continue;
      for (int h = 0; h < groups; ++h) {
        if (st.rows[h] == 0) continue;
        st.helmert(g, h) += (SA[g].array() * SA[h].transpose().array()).sum();
      }
      st.helmert(g, g) += st.rows[g] - 2.0 * trace_P[g];
    }
  }
  st.defined = true;
  return st;
}

}  // namespace vce
}  // namespace handeye_ata
