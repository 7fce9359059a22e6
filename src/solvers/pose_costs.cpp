#include "handeye_ata/solvers/pose_costs.h"

#include <ceres/sized_cost_function.h>

#include <cmath>


namespace handeye_ata {
namespace pose_costs {

namespace {

using Matrix67 = Eigen::Matrix<double, 6, 7, Eigen::RowMajor>;

// Block value [qx, qy, qz, qw, tx, ty, tz] -> isometry (the quaternion is kept unit by the manifold).
Eigen::Isometry3d pose(const double* p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p[3], p[0], p[1], p[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[4], p[5], p[6]);
  return T;
}

// d(A B) from d(A), and from d(B).
Matrix6d leftFactor(const Eigen::Isometry3d& A, const Eigen::Isometry3d& B) {
  Matrix6d M = Matrix6d::Identity();
  M.block<3, 3>(3, 0) = -skew(A.linear() * B.translation());
  return M;
}
Matrix6d rightFactor(const Eigen::Isometry3d& A) {
  Matrix6d M = Matrix6d::Zero();
  M.block<3, 3>(0, 0) = A.linear();
  M.block<3, 3>(3, 3) = A.linear();
  return M;
}
// d(A^-1) from d(A).
Matrix6d inverseFactor(const Eigen::Isometry3d& A) {
  const Eigen::Matrix3d Rt = A.linear().transpose();
  Matrix6d M = Matrix6d::Zero();
  M.block<3, 3>(0, 0) = -Rt;
  M.block<3, 3>(3, 0) = -Rt * skew(A.translation());
  M.block<3, 3>(3, 3) = -Rt;
  return M;
}

// r of T_p against T_m and dr / d(T_p).
void residual(const Eigen::Isometry3d& Tp, const Eigen::Isometry3d& Tm, double sr, double st, double* r,
              Matrix6d* J) {
  const Eigen::Matrix3d Rpt = Tp.linear().transpose();
  const Eigen::Vector3d phi = logSO3(Rpt * Tm.linear());
  const Eigen::Vector3d dt = Tm.translation() - Tp.translation();
  const Eigen::Vector3d td = Rpt * dt;
  for (int k = 0; k < 3; ++k) {
    r[k] = phi(k) / sr;
    r[3 + k] = td(k) / st;
  }
  if (!J) return;
  J->setZero();
  J->block<3, 3>(0, 0) = -inverseLeftJacobianSO3(phi) * Rpt / sr;
  J->block<3, 3>(3, 0) = Rpt * skew(dt) / st;
  J->block<3, 3>(3, 3) = -Rpt / st;
}

// The Jacobian Ceres wants for a block, from the one over [w; dt] (see the header). The quaternion part of
// P is that of EigenQuaternionManifold at x = (v, w): d/dd of [d, 0] * x is [w I - [v]_x; -v^T].
void toAmbient(const Matrix6d& J_tangent, const double* block, double* out) {
  const Eigen::Vector3d v(block[0], block[1], block[2]);
  Eigen::Matrix<double, 4, 3> Pq;
  Pq.topRows<3>() = block[3] * Eigen::Matrix3d::Identity() - skew(v);
  Pq.row(3) = -v.transpose();
  Eigen::Map<Matrix67> J(out);
  J.leftCols<4>() = 2.0 * J_tangent.leftCols<3>() * Pq.transpose();
  J.rightCols<3>() = J_tangent.rightCols<3>();
}

class MeasuredPoseCost : public ceres::SizedCostFunction<6, 7> {
 public:
  MeasuredPoseCost(const Eigen::Isometry3d& m, double sr, double st) : m_(m), sr_(sr), st_(st) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    Matrix6d J;
    residual(pose(p[0]), m_, sr_, st_, r, jacobians ? &J : nullptr);
    if (jacobians && jacobians[0]) toAmbient(J, p[0], jacobians[0]);
    return true;
  }

 private:
  Eigen::Isometry3d m_;
  double sr_, st_;
};

// The left camera's prediction U V W with U = H^-1, V = parent_T_anchor, W = F, and its factors' Jacobians.
struct LeftPrediction {
  Eigen::Isometry3d T;
  Matrix6d dH, dF, dE;
};

LeftPrediction predictLeft(bool eye_in_hand, const Eigen::Isometry3d& H, const Eigen::Isometry3d& F,
                           const Eigen::Isometry3d& E) {
  LeftPrediction p;
  const Eigen::Isometry3d U = H.inverse();
  const Eigen::Isometry3d V = eye_in_hand ? E.inverse() : E;
  const Eigen::Isometry3d VW = V * F, UV = U * V;
  p.T = U * VW;
  p.dH = leftFactor(U, VW) * inverseFactor(H);
  p.dF = rightFactor(UV);
  p.dE = rightFactor(U) * leftFactor(V, F);
  if (eye_in_hand) p.dE = p.dE * inverseFactor(E);
  return p;
}

class LeftCameraCost : public ceres::SizedCostFunction<6, 7, 7, 7> {
 public:
  LeftCameraCost(Setup setup, const Eigen::Isometry3d& m, double sr, double st)
      : eye_in_hand_(setup == Setup::EyeInHand), m_(m), sr_(sr), st_(st) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const LeftPrediction pred = predictLeft(eye_in_hand_, pose(p[0]), pose(p[1]), pose(p[2]));
    Matrix6d J;
    residual(pred.T, m_, sr_, st_, r, jacobians ? &J : nullptr);
    if (!jacobians) return true;
    if (jacobians[0]) toAmbient(J * pred.dH, p[0], jacobians[0]);
    if (jacobians[1]) toAmbient(J * pred.dF, p[1], jacobians[1]);
    if (jacobians[2]) toAmbient(J * pred.dE, p[2], jacobians[2]);
    return true;
  }

 private:
  bool eye_in_hand_;
  Eigen::Isometry3d m_;
  double sr_, st_;
};

class RightCameraCost : public ceres::SizedCostFunction<6, 7, 7, 7, 7> {
 public:
  RightCameraCost(Setup setup, const Eigen::Isometry3d& m, double sr, double st)
      : eye_in_hand_(setup == Setup::EyeInHand), m_(m), sr_(sr), st_(st) {}
  bool Evaluate(double const* const* p, double* r, double** jacobians) const override {
    const LeftPrediction left = predictLeft(eye_in_hand_, pose(p[0]), pose(p[1]), pose(p[2]));
    const Eigen::Isometry3d G = pose(p[3]), Gi = G.inverse();
    Matrix6d J;
    residual(Gi * left.T, m_, sr_, st_, r, jacobians ? &J : nullptr);
    if (!jacobians) return true;
    const Matrix6d through = J * rightFactor(Gi);
    if (jacobians[0]) toAmbient(through * left.dH, p[0], jacobians[0]);
    if (jacobians[1]) toAmbient(through * left.dF, p[1], jacobians[1]);
    if (jacobians[2]) toAmbient(through * left.dE, p[2], jacobians[2]);
    if (jacobians[3]) toAmbient(J * leftFactor(Gi, left.T) * inverseFactor(G), p[3], jacobians[3]);
    return true;
  }

 private:
  bool eye_in_hand_;
  Eigen::Isometry3d m_;
  double sr_, st_;
};

}  // namespace

Eigen::Matrix3d inverseLeftJacobianSO3(const Eigen::Vector3d& w) {
  // J_l^-1 = I - [w]_x / 2 + c [w]_x^2,  c = 1/theta^2 - (1 + cos theta) / (2 theta sin theta).
  const double theta = w.norm();
  const Eigen::Matrix3d W = skew(w);
  double c;
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    c = 1.0 / 12.0 + t2 / 720.0 + t2 * t2 / 30240.0;
  } else {
    c = 1.0 / (theta * theta) - (1.0 + std::cos(theta)) / (2.0 * theta * std::sin(theta));
  }
  return Eigen::Matrix3d::Identity() - 0.5 * W + c * W * W;
}

ceres::CostFunction* measuredPose(const Eigen::Isometry3d& measured, double sigma_r, double sigma_t) {
  return new MeasuredPoseCost(measured, sigma_r, sigma_t);
}
ceres::CostFunction* leftCamera(Setup setup, const Eigen::Isometry3d& measured, double sigma_r, double sigma_t) {
  return new LeftCameraCost(setup, measured, sigma_r, sigma_t);
}
ceres::CostFunction* rightCamera(Setup setup, const Eigen::Isometry3d& measured, double sigma_r, double sigma_t) {
  return new RightCameraCost(setup, measured, sigma_r, sigma_t);
}

}  // namespace pose_costs
}  // namespace handeye_ata
