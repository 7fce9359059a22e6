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

// Pass 1: the Schur complement S = V - sum_i W_i^T U_i^-1 W_i of the sample blocks, and the reduced gradient
// g_y - sum_i W_i^T U_i^-1 g_xi. False when some U_i is not positive definite.
bool reduceToShared(int samples, int p, const BlocksOf& blocks_of, std::vector<Block>* blocks, Eigen::MatrixXd* S,
                    Eigen::VectorXd* g_reduced) {
  Matrix6 U;
  Matrix6P W;
  Vector6 gx;
  *S = Eigen::MatrixXd::Zero(p, p);
  *g_reduced = Eigen::VectorXd::Zero(p);
  for (int i = -1; i < samples; ++i) {
    blocks->clear();
    blocks_of(i, blocks);
    for (const Block& b : *blocks) {
      S->noalias() += b.Jy.transpose() * b.Jy;
      g_reduced->noalias() += b.Jy.transpose() * b.r;
    }
    if (i < 0) continue;
    sampleNormals(*blocks, p, &U, &W, &gx);
    const Eigen::LLT<Matrix6> llt(U);
    if (llt.info() != Eigen::Success) return false;
    S->noalias() -= W.transpose() * llt.solve(W);
    g_reduced->noalias() -= W.transpose() * llt.solve(gx);
  }
  return true;
}

// What pass 2 sums per group: A_g and sum_a P_aa over the samples so far; of the current sample, M_ig, C_ig and
// the products the Helmert terms take from them (X = U_i^-1 M_ig, Y = U_i^-1 C_ig, Z = C_ig S^-1).
struct GroupSums {
  GroupSums(int groups, int p)
      : A(groups, MatrixPP::Zero(p, p)),
        trace_P(groups, 0.0),
        M(groups),
        X(groups),
        C(groups),
        Y(groups),
        Z(groups),
        touched(groups) {}
  std::vector<MatrixPP> A;
  std::vector<double> trace_P;
  std::vector<Matrix6> M, X;
  std::vector<Matrix6P> C, Y, Z;
  std::vector<bool> touched;  // the group has rows on the current sample's own block
  RowsP G;                    // G_a of the current block's rows
};

// One block of sample i (-1: a shared-only one): its rows' counts and sums of squares per group (with `step`, also
// those after the step), A_g += G_a^T G_a, and the sample's M_ig += Jx_a^T Jx_a and C_ig += Jx_a^T G_a, with
// G_a = Jy_a - Jx_a U_i^-1 W_i.
void addBlock(const Block& b, int i, int p, const Matrix6P& UiW, Step* step, GroupSums* sums, Statistics* st) {
  const bool has_x = b.Jx.cols() > 0;
  RowsP& G = sums->G;
  if (has_x) {
    G.noalias() = b.Jy - b.Jx * UiW;
  } else {
    G = b.Jy;
  }
  if (step) {
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kMaxBlockRows, 1> after = b.r + b.Jy * step->dy;
    if (has_x) after.noalias() += b.Jx * step->dx[static_cast<size_t>(i)];
    for (int a = 0; a < after.size(); ++a)
      if (b.group(a) >= 0) step->sum_squares[static_cast<size_t>(b.group(a))] += after(a) * after(a);
  }
  for (int a = 0; a < b.r.size(); ++a) {
    const int g = b.group(a);
    if (g < 0) continue;  // a prior of fixed weight: in the normals (pass 1), in no group
    ++st->rows[g];
    st->sum_squares[g] += b.r(a) * b.r(a);
    sums->A[g].noalias() += G.row(a).transpose() * G.row(a);
    if (!has_x) continue;
    if (!sums->touched[g]) {
      sums->touched[g] = true;
      sums->M[g].setZero();
      sums->C[g].setZero(6, p);
    }
    sums->M[g].noalias() += b.Jx.row(a).transpose() * b.Jx.row(a);
    sums->C[g].noalias() += b.Jx.row(a).transpose() * G.row(a);
  }
}

// Sample i's share of sum_a P_aa, tr(U_i^-1 M_ig), and with `helmert` of F_gh:
// tr(U_i^-1 M_ig U_i^-1 M_ih) + 2 tr(U_i^-1 C_ih S^-1 C_ig^T).
void addSampleTraces(const Matrix6& Ui, const MatrixPP& Sf, bool helmert, GroupSums* sums, Statistics* st) {
  const int groups = static_cast<int>(sums->touched.size());
  for (int g = 0; g < groups; ++g) {
    if (!sums->touched[g]) continue;
    sums->X[g] = Ui * sums->M[g];
    sums->trace_P[g] += sums->X[g].trace();
    if (helmert) {
      sums->Y[g].noalias() = Ui * sums->C[g];
      sums->Z[g].noalias() = sums->C[g] * Sf;
    }
  }
  if (!helmert) return;
  for (int g = 0; g < groups; ++g) {
    if (!sums->touched[g]) continue;
    for (int h = 0; h < groups; ++h) {
      if (!sums->touched[h]) continue;
      // tr(X_g X_h) = sum of X_g .* X_h^T
      st->helmert(g, h) +=
          (sums->X[g].array() * sums->X[h].transpose().array()).sum() + 2.0 * traceOfProduct(sums->Y[h], sums->Z[g]);
    }
  }
}

// Pass 2 on sample i (-1: the shared-only blocks): U_i^-1, the step's dx_i, and every block's terms.
void addSample(int i, int p, const BlocksOf& blocks_of, const MatrixPP& Sf, bool helmert, Step* step,
               std::vector<Block>* blocks, GroupSums* sums, Statistics* st) {
  blocks->clear();
  blocks_of(i, blocks);
  Matrix6 U;
  Matrix6P W;
  Vector6 gx;
  Matrix6 Ui = Matrix6::Zero();
  Matrix6P UiW = Matrix6P::Zero(6, p);
  if (i >= 0) {
    sampleNormals(*blocks, p, &U, &W, &gx);
    Ui = U.llt().solve(Matrix6::Identity());
    UiW = Ui * W;
    if (step) step->dx[static_cast<size_t>(i)] = -(Ui * (gx + W * step->dy));
  }
  std::fill(sums->touched.begin(), sums->touched.end(), false);
  for (const Block& b : *blocks) addBlock(b, i, p, UiW, step, sums, st);
  if (i >= 0) addSampleTraces(Ui, Sf, helmert, sums, st);
}

// The shared part of sum_a P_aa, tr(S^-1 A_g), the redundancies r_g = n_g - sum_a P_aa, and with `helmert` the
// rest of F_gh: tr(S^-1 A_g S^-1 A_h) + delta_gh (n_g - 2 sum_a P_aa).
void finishGroups(const MatrixPP& Sf, bool helmert, GroupSums* sums, Statistics* st) {
  const int groups = static_cast<int>(sums->A.size());
  std::vector<MatrixPP> SA(groups);
  for (int g = 0; g < groups; ++g) {
    SA[g].noalias() = Sf * sums->A[g];
    sums->trace_P[g] += SA[g].trace();
    st->redundancy[g] = st->rows[g] - sums->trace_P[g];
  }
  if (!helmert) return;
  for (int g = 0; g < groups; ++g) {
    if (st->rows[g] == 0) continue;
    for (int h = 0; h < groups; ++h) {
      if (st->rows[h] == 0) continue;
      st->helmert(g, h) += (SA[g].array() * SA[h].transpose().array()).sum();
    }
    st->helmert(g, g) += st->rows[g] - 2.0 * sums->trace_P[g];
  }
}

}  // namespace

Statistics compute(int samples, int p, int groups, const BlocksOf& blocks_of, bool helmert, Step* step) {
  Statistics st;
  st.rows.assign(groups, 0);
  st.sum_squares.assign(groups, 0.0);
  st.redundancy.assign(groups, 0.0);
  if (p > kMaxShared) return st;
  std::vector<Block> blocks;
  Eigen::MatrixXd S;
  Eigen::VectorXd g_reduced;
  if (!reduceToShared(samples, p, blocks_of, &blocks, &S, &g_reduced)) return st;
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
  GroupSums sums(groups, p);
  if (helmert) st.helmert = Eigen::MatrixXd::Zero(groups, groups);
  for (int i = -1; i < samples; ++i) addSample(i, p, blocks_of, Sf, helmert, step, &blocks, &sums, &st);
  finishGroups(Sf, helmert, &sums, &st);
  st.defined = true;
  return st;
}

}  // namespace vce
}  // namespace handeye_ata
