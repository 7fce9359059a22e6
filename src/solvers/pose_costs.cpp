#include "handeye_ata/solvers/pose_costs.h"

#include <Eigen/Cholesky>
#include <algorithm>
#include <cmath>

#include "handeye_ata/core/projection.h"

namespace handeye_ata {
namespace pose_costs {

namespace {

using RowJacobian = Eigen::Matrix<double, Eigen::Dynamic, 6, Eigen::RowMajor, TangentCost::kMaxRows, 6>;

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

// The whitened residual of T_p against T_m and dr / d(T_p).
void poseResidual(const Eigen::Isometry3d& Tp, const Eigen::Isometry3d& Tm, const Whitening& w, double* r,
                  Matrix6d* J) {
  const Eigen::Matrix3d Rpt = Tp.linear().transpose();
  const Eigen::Vector3d phi = logSO3(Rpt * Tm.linear());
  const Eigen::Vector3d dt = Tm.translation() - Tp.translation();
  Vector6d e;
  e << phi, Rpt * dt;
  Vector6d scale;
  for (int k = 0; k < 6; ++k) scale(k) = *w.scale[static_cast<size_t>(k)];
  Eigen::Map<Vector6d> residual(r);
  residual = scale.asDiagonal() * (w.sqrt_information * e);
  if (!J) return;
  Matrix6d de = Matrix6d::Zero();
  de.block<3, 3>(0, 0) = -inverseLeftJacobianSO3(phi) * Rpt;
  de.block<3, 3>(3, 0) = Rpt * skew(dt);
  de.block<3, 3>(3, 3) = -Rpt;
  *J = scale.asDiagonal() * (w.sqrt_information * de);
}

void store(const Matrix6d& J, double* out) {
  if (!out) return;
  Eigen::Map<Eigen::Matrix<double, 6, 6, Eigen::RowMajor>> target(out);
  target = J;
}

class MeasuredPoseCost : public TangentCost {
 public:
  MeasuredPoseCost(const Eigen::Isometry3d& m, const Whitening& w) : m_(m), w_(w) {
    set_num_residuals(6);
    mutable_parameter_block_sizes()->push_back(7);
  }
  bool evaluateTangent(double const* const* p, double* r, double** jacobians) const override {
    Matrix6d J;
    const bool want = jacobians && jacobians[0];
    poseResidual(poseOfBlock(p[0]), m_, w_, r, want ? &J : nullptr);
    if (want) store(J, jacobians[0]);
    return true;
  }
  NoiseGroup rowGroup(int row) const override { return w_.group[static_cast<size_t>(row)]; }

 private:
  Eigen::Isometry3d m_;
  Whitening w_;
};

class CameraPoseCost : public TangentCost {
 public:
  CameraPoseCost(Setup setup, const Eigen::Isometry3d& m, const Whitening& w, bool right)
      : setup_(setup), m_(m), w_(w), right_(right) {
    set_num_residuals(6);
    for (int k = 0; k < (right ? 4 : 3); ++k) mutable_parameter_block_sizes()->push_back(7);
  }
  bool evaluateTangent(double const* const* p, double* r, double** jacobians) const override {
    const Eigen::Isometry3d E = right_ ? poseOfBlock(p[3]) : Eigen::Isometry3d::Identity();
    const Prediction pred =
        predictCamera(setup_, poseOfBlock(p[0]), poseOfBlock(p[1]), poseOfBlock(p[2]), right_ ? &E : nullptr);
    Matrix6d J;
    poseResidual(pred.T, m_, w_, r, jacobians ? &J : nullptr);
    if (!jacobians) return true;
    if (jacobians[0]) store(J * pred.dH, jacobians[0]);
    if (jacobians[1]) store(J * pred.dF, jacobians[1]);
    if (jacobians[2]) store(J * pred.dB, jacobians[2]);
    if (right_ && jacobians[3]) store(J * pred.dE, jacobians[3]);
    return true;
  }
  NoiseGroup rowGroup(int row) const override { return w_.group[static_cast<size_t>(row)]; }

 private:
  Setup setup_;
  Eigen::Isometry3d m_;
  Whitening w_;
  bool right_;
};

class CornerCost : public TangentCost {
 public:
  CornerCost(const CornerModel& model, const Eigen::Vector3d& X, const Eigen::Vector2d& m, const Prediction* pred,
             bool right, const double* scale)
      : model_(model), X_(X), m_(m), pred_(pred), right_(right), scale_(scale) {
    set_num_residuals(2);
    for (int k = 0; k < poseBlocks(); ++k) mutable_parameter_block_sizes()->push_back(7);
    for (bool estimated : model.estimated)
      if (estimated) mutable_parameter_block_sizes()->push_back(2);
  }
  bool evaluateTangent(double const* const* p, double* r, double** jacobians) const override {
    const Prediction& pred = *pred_;
    Intrinsics in = model_.fixed;
    bool any = false;
    for (int b = 0, k = poseBlocks(); b < kModelBlocks; ++b) {
      if (!model_.estimated[static_cast<size_t>(b)]) continue;
      setModelBlock(static_cast<ModelBlock>(b), p[k++], &in);
      any = true;
    }
    const Eigen::Vector3d RX = pred.T.linear() * X_;
    Eigen::Matrix<double, 2, 3> dpix;
    Eigen::Matrix<double, 2, 6> dmodel;
    const Eigen::Vector2d pixel =
        projectPoint(in, RX + pred.T.translation(), &dpix, any && jacobians ? &dmodel : nullptr);
    if (!pixel.allFinite()) return false;  // behind the camera: Ceres rejects the step
    const double s = *scale_;
    r[0] = s * (pixel.x() - m_.x());
    r[1] = s * (pixel.y() - m_.y());
    if (!jacobians) return true;
    Eigen::Matrix<double, 3, 6> dp;
    dp << -skew(RX), Eigen::Matrix3d::Identity();
    const Eigen::Matrix<double, 2, 6> J = s * dpix * dp;
    const Matrix6d* maps[4] = {&pred.dH, &pred.dF, &pred.dB, &pred.dE};
    for (int k = 0; k < poseBlocks(); ++k) {
      if (!jacobians[k]) continue;
      Eigen::Map<Eigen::Matrix<double, 2, 6, Eigen::RowMajor>> target(jacobians[k]);
      target = J * *maps[k];
    }
    for (int b = 0, k = poseBlocks(); b < kModelBlocks; ++b) {
      if (!model_.estimated[static_cast<size_t>(b)]) continue;
      if (jacobians[k]) {
        Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> target(jacobians[k]);
        target = s * dmodel.middleCols<2>(2 * b);
      }
      ++k;
    }
    return true;
  }
  NoiseGroup rowGroup(int) const override { return NoiseGroup::Pixel; }

 private:
  int poseBlocks() const { return right_ ? 4 : 3; }
  CornerModel model_;
  Eigen::Vector3d X_;
  Eigen::Vector2d m_;
  const Prediction* pred_;
  bool right_;
  const double* scale_;
};

class BlockPriorCost : public TangentCost {
 public:
  BlockPriorCost(const Eigen::Vector2d& prior, const Eigen::Vector2d& sigma) : prior_(prior), sigma_(sigma) {
    set_num_residuals(2);
    mutable_parameter_block_sizes()->push_back(2);
  }
  bool evaluateTangent(double const* const* p, double* r, double** jacobians) const override {
    for (int a = 0; a < 2; ++a) r[a] = (p[0][a] - prior_(a)) / sigma_(a);
    if (jacobians && jacobians[0]) {
      Eigen::Map<Eigen::Matrix<double, 2, 2, Eigen::RowMajor>> J(jacobians[0]);
      J = sigma_.cwiseInverse().asDiagonal();
    }
    return true;
  }
  NoiseGroup rowGroup(int) const override { return kFixedPrior; }

 private:
  Eigen::Vector2d prior_, sigma_;
};

}  // namespace

bool TangentCost::Evaluate(double const* const* parameters, double* residuals, double** jacobians) const {
  const int rows = num_residuals();
  const int blocks = static_cast<int>(parameter_block_sizes().size());
  double tangent[kMaxBlocks][kMaxRows * 6];
  double* tangent_ptr[kMaxBlocks] = {};
  if (jacobians) {
    for (int k = 0; k < blocks; ++k) tangent_ptr[k] = jacobians[k] ? tangent[k] : nullptr;
  }
  if (!evaluateTangent(parameters, residuals, jacobians ? tangent_ptr : nullptr)) return false;
  if (!jacobians) return true;
  for (int k = 0; k < blocks; ++k) {
    if (!jacobians[k]) continue;
    const int size = parameter_block_sizes()[static_cast<size_t>(k)];
    if (size != 7) {  // Euclidean: the tangent is the block itself
      std::copy(tangent[k], tangent[k] + rows * size, jacobians[k]);
      continue;
    }
    // The quaternion part of P is that of EigenQuaternionManifold at x = (v, w): d/dd of [d, 0] * x is
    // [w I - [v]_x; -v^T].
    const double* b = parameters[k];
    const Eigen::Vector3d v(b[0], b[1], b[2]);
    Eigen::Matrix<double, 4, 3> Pq;
    Pq.topRows<3>() = b[3] * Eigen::Matrix3d::Identity() - skew(v);
    Pq.row(3) = -v.transpose();
    const Eigen::Map<const RowJacobian> Jt(tangent[k], rows, 6);
    Eigen::Map<Eigen::Matrix<double, Eigen::Dynamic, 7, Eigen::RowMajor>> J(jacobians[k], rows, 7);
    J.leftCols<4>() = 2.0 * Jt.leftCols<3>() * Pq.transpose();
    J.rightCols<3>() = Jt.rightCols<3>();
  }
  return true;
}

Eigen::Isometry3d poseOfBlock(const double* p) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = Eigen::Quaterniond(p[3], p[0], p[1], p[2]).normalized().toRotationMatrix();
  T.translation() = Eigen::Vector3d(p[4], p[5], p[6]);
  return T;
}

Prediction predictCamera(Setup setup, const Eigen::Isometry3d& H, const Eigen::Isometry3d& F,
                         const Eigen::Isometry3d& B, const Eigen::Isometry3d* E) {
  // The left camera's prediction U V W with U = H^-1, V = parent_T_anchor, W = F.
  const bool eye_in_hand = setup == Setup::EyeInHand;
  Prediction p;
  const Eigen::Isometry3d U = H.inverse();
  const Eigen::Isometry3d V = eye_in_hand ? B.inverse() : B;
  const Eigen::Isometry3d VW = V * F, UV = U * V;
  p.T = U * VW;
  p.dH = leftFactor(U, VW) * inverseFactor(H);
  p.dF = rightFactor(UV);
  p.dB = rightFactor(U) * leftFactor(V, F);
  if (eye_in_hand) p.dB = p.dB * inverseFactor(B);
  if (!E) return p;
  // The right camera: E^-1 * (the left prediction).
  const Eigen::Isometry3d Ei = E->inverse();
  const Matrix6d through = rightFactor(Ei);
  p.dE = leftFactor(Ei, p.T) * inverseFactor(*E);
  p.T = Ei * p.T;
  p.dH = through * p.dH;
  p.dF = through * p.dF;
  p.dB = through * p.dB;
  return p;
}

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

Whitening uniformWhitening(const double* scale_rotation, NoiseGroup rotation, const double* scale_translation,
                           NoiseGroup translation) {
  Whitening w;
  for (size_t k = 0; k < 6; ++k) {
    w.scale[k] = k < 3 ? scale_rotation : scale_translation;
    w.group[k] = k < 3 ? rotation : translation;
  }
  return w;
}

Whitening covarianceWhitening(const Matrix6d& covariance, const double* scale, NoiseGroup group) {
  // C = M M^T (Cholesky) gives C^-1 = M^-T M^-1, so L = M^-1 whitens: |L e|^2 = e^T C^-1 e.
  Whitening w = uniformWhitening(scale, group, scale, group);
  const Eigen::LLT<Matrix6d> llt(covariance);
  w.sqrt_information = llt.matrixL().solve(Matrix6d::Identity());
  return w;
}

Whitening pnpWhitening(const Eigen::Isometry3d& measured, const double* scale_of_group) {
  // The rotation part of e is already on the target's axes (log(R_p^T R_m)); the translation part R_p^T dt is
  // turned onto the camera's by R_m.
  const NoiseGroup rows[6] = {NoiseGroup::CameraRotation,       NoiseGroup::CameraRotation,
                              NoiseGroup::CameraRotationNormal, NoiseGroup::CameraTranslation,
                              NoiseGroup::CameraTranslation,    NoiseGroup::CameraTranslationAxial};
  Whitening w;
  for (size_t k = 0; k < 6; ++k) {
    w.group[k] = rows[k];
    w.scale[k] = scale_of_group + static_cast<int>(rows[k]);
  }
  w.sqrt_information.bottomRightCorner<3, 3>() = measured.linear();
  return w;
}

TangentCost* measuredPose(const Eigen::Isometry3d& measured, const Whitening& whitening) {
  return new MeasuredPoseCost(measured, whitening);
}
TangentCost* leftCamera(Setup setup, const Eigen::Isometry3d& measured, const Whitening& whitening) {
  return new CameraPoseCost(setup, measured, whitening, false);
}
TangentCost* rightCamera(Setup setup, const Eigen::Isometry3d& measured, const Whitening& whitening) {
  return new CameraPoseCost(setup, measured, whitening, true);
}
TangentCost* corner(const CameraModel& camera, const Eigen::Vector3d& target_point, const Eigen::Vector2d& measured,
                    const Prediction* prediction, bool right, const double* scale) {
  return new CornerCost(CornerModel{intrinsicsOf(camera)}, target_point, measured, prediction, right, scale);
}
TangentCost* corner(const CornerModel& model, const Eigen::Vector3d& target_point, const Eigen::Vector2d& measured,
                    const Prediction* prediction, bool right, const double* scale) {
  return new CornerCost(model, target_point, measured, prediction, right, scale);
}
TangentCost* blockPrior(const Eigen::Vector2d& prior, const Eigen::Vector2d& sigma) {
  return new BlockPriorCost(prior, sigma);
}

Eigen::Vector2d modelBlockOf(const Intrinsics& in, ModelBlock block) {
  switch (block) {
    case kFocal:
      return {in.fx, in.fy};
    case kPrincipalPoint:
      return {in.cx, in.cy};
    case kRadial:
      return {in.k1, in.k2};
  }
  return Eigen::Vector2d::Zero();
}

void setModelBlock(ModelBlock block, const double* v, Intrinsics* in) {
  switch (block) {
    case kFocal:
      in->fx = v[0];
      in->fy = v[1];
      return;
    case kPrincipalPoint:
      in->cx = v[0];
      in->cy = v[1];
      return;
    case kRadial:
      in->k1 = v[0];
      in->k2 = v[1];
      return;
  }
}

}  // namespace pose_costs
}  // namespace handeye_ata
