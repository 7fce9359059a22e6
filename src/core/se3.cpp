#include "handeye_ata/core/se3.h"

#include <Eigen/Eigenvalues>
#include <algorithm>
#include <cmath>
#include <vector>

namespace handeye_ata {

Eigen::Matrix3d skew(const Eigen::Vector3d& w) {
  Eigen::Matrix3d S;
  S << 0.0, -w.z(), w.y(),  //
      w.z(), 0.0, -w.x(),   //
      -w.y(), w.x(), 0.0;
  return S;
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& rotation_vector) {
  // The quaternion route stays accurate at every angle (sin(theta/2)/theta has no cancellation).
  const double theta = rotation_vector.norm();
  if (theta < 1e-12) {
    return Eigen::Matrix3d::Identity() + skew(rotation_vector);
  }
  return Eigen::AngleAxisd(theta, rotation_vector / theta).toRotationMatrix();
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  // Eqs. 33-34 divide by sin(theta), which loses all precision near 0 and pi; going through the unit
  // quaternion with atan2 gives the same vector with full precision over [0, pi].
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  const Eigen::Vector3d v = q.vec();
  const double s = v.norm();
  if (s < 1e-15) {
    return 2.0 * v;  // first order; exact to rounding for s this small
  }
  const double theta = 2.0 * std::atan2(s, q.w());
  return v * (theta / s);
}

double rotationAngle(const Eigen::Matrix3d& R) { return logSO3(R).norm(); }

Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& rotation_vector) {
  // Eq. 35 written with the rotation vector w = theta * n, [w]_x = theta [n]_x.
  const double theta = rotation_vector.norm();
  const Eigen::Matrix3d W = skew(rotation_vector);
  double a, b;  // (1 - cos)/theta^2, (theta - sin)/theta^3
  if (theta < 1e-4) {
    const double t2 = theta * theta;
    a = 0.5 - t2 / 24.0 + t2 * t2 / 720.0;
    b = 1.0 / 6.0 - t2 / 120.0 + t2 * t2 / 5040.0;
  } else {
    a = (1.0 - std::cos(theta)) / (theta * theta);
    b = (theta - std::sin(theta)) / (theta * theta * theta);
  }
  return Eigen::Matrix3d::Identity() + a * W + b * W * W;
}

Eigen::Isometry3d expSE3(const Vector6d& twist) {
  const Eigen::Vector3d w = twist.head<3>();
  const Eigen::Vector3d v = twist.tail<3>();
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = expSO3(w);
  T.translation() = leftJacobianSO3(w) * v;  // Eq. 36 inverted: t = V v
  return T;
}

Vector6d logSE3(const Eigen::Isometry3d& T) {
  const Eigen::Vector3d w = logSO3(T.linear());
  Vector6d twist;
  twist.head<3>() = w;
  // Eq. 36. V is invertible for theta < 2 pi; near pi it is still well conditioned.
  twist.tail<3>() = leftJacobianSO3(w).partialPivLu().solve(T.translation());
  return twist;
}

Matrix6d adjoint(const Eigen::Isometry3d& T) {
  // Eq. 13: [omega; v] -> [R omega; [t]_x R omega + R v].
  Matrix6d Ad = Matrix6d::Zero();
  const Eigen::Matrix3d R = T.linear();
  Ad.topLeftCorner<3, 3>() = R;
  Ad.bottomLeftCorner<3, 3>() = skew(T.translation()) * R;
  Ad.bottomRightCorner<3, 3>() = R;
  return Ad;
}

Eigen::Isometry3d makePose(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = expSO3(rotation_vector);
  T.translation() = translation;
  return T;
}

Eigen::Isometry3d makePose(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation) {
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  T.linear() = q.normalized().toRotationMatrix();
  T.translation() = translation;
  return T;
}

Eigen::Quaterniond canonicalQuaternion(const Eigen::Matrix3d& R) {
  Eigen::Quaterniond q(R);
  q.normalize();
  if (q.w() < 0.0) q.coeffs() *= -1.0;
  return q;
}

PoseError poseError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth) {
  PoseError e;
  e.translation = (estimate.translation() - truth.translation()).norm();           // Eq. 27
  e.rotation_rad = logSO3(estimate.linear() * truth.linear().transpose()).norm();  // Eqs. 28-29
  return e;
}

Vector6d rightError(const Eigen::Isometry3d& reference, const Eigen::Isometry3d& pose) {
  Vector6d e;
  e.head<3>() = logSO3(reference.linear().transpose() * pose.linear());
  e.tail<3>() = reference.linear().transpose() * (pose.translation() - reference.translation());
  return e;
}

Eigen::Isometry3d meanPose(const std::vector<Eigen::Isometry3d>& poses) {
  Eigen::Matrix4d M = Eigen::Matrix4d::Zero();
  Eigen::Vector3d t = Eigen::Vector3d::Zero();
  for (const auto& T : poses) {
    const Eigen::Quaterniond q(T.linear());
    const Eigen::Vector4d c = q.normalized().coeffs();
    M += c * c.transpose();
    t += T.translation();
  }
  Eigen::Isometry3d mean = Eigen::Isometry3d::Identity();
  if (poses.empty()) return mean;
  Eigen::SelfAdjointEigenSolver<Eigen::Matrix4d> eig(M);
  const Eigen::Vector4d c = eig.eigenvectors().col(3);
  mean.linear() = Eigen::Quaterniond(c(3), c(0), c(1), c(2)).normalized().toRotationMatrix();
  mean.translation() = t / static_cast<double>(poses.size());
  return mean;
}

double median(std::vector<double> values) {
  if (values.empty()) return 0.0;
  std::nth_element(values.begin(), values.begin() + values.size() / 2, values.end());
  return values[values.size() / 2];
}

Eigen::Isometry3d robustMeanPose(const std::vector<Eigen::Isometry3d>& poses, double threshold,
                                 std::vector<bool>* inliers) {
  std::vector<bool> keep(poses.size(), true);
  Eigen::Isometry3d mean = meanPose(poses);
  for (int round = 0; round < 3 && poses.size() > 2; ++round) {
    std::vector<double> dr(poses.size()), dt(poses.size());
    for (size_t i = 0; i < poses.size(); ++i) {
      const PoseError e = poseError(poses[i], mean);
      dr[i] = e.rotation_rad;
      dt[i] = e.translation;
    }
    // The floor keeps round-off from splitting noise-free data.
    const double limit_r = threshold * std::max(median(dr), 1e-12);
    const double limit_t = threshold * std::max(median(dt), 1e-12 * (1.0 + mean.translation().norm()));
    std::vector<Eigen::Isometry3d> kept;
    for (size_t i = 0; i < poses.size(); ++i) {
      keep[i] = dr[i] <= limit_r && dt[i] <= limit_t;
      if (keep[i]) kept.push_back(poses[i]);
    }
    if (kept.empty()) break;
    mean = meanPose(kept);
  }
  if (inliers) *inliers = keep;
  return mean;
}

bool isRotation(const Eigen::Matrix3d& R, double tolerance) {
  if (!R.allFinite()) return false;
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  return orth <= tolerance && R.determinant() > 0.0;
}

bool isFinite(const Eigen::Isometry3d& T) { return T.matrix().topRows<3>().allFinite(); }

bool isCovariance(const Matrix6d& C) {
  if (!C.allFinite()) return false;
  const double scale = C.cwiseAbs().maxCoeff();
  if (!((C - C.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (C + C.transpose()));
  return eig.info() == Eigen::Success && eig.eigenvalues()(0) > 0.0;
}

bool isPositiveSemidefinite(const Matrix6d& C) {
  if (!C.allFinite()) return false;
  const double scale = C.cwiseAbs().maxCoeff();
  if (scale == 0.0) return true;
  if (!((C - C.transpose()).cwiseAbs().maxCoeff() <= 1e-9 * scale)) return false;
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(0.5 * (C + C.transpose()));
  return eig.info() == Eigen::Success && eig.eigenvalues()(0) >= -1e-12 * eig.eigenvalues()(5);
}

}  // namespace handeye_ata
