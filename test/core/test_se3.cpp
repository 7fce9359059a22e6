// Identities of the SE(3) utilities on random samples, including rotations near 0 and near pi.
#include <gtest/gtest.h>

#include <random>

#include "handeye_ata/core/se3.h"
#include "test_util.h"

using namespace handeye_ata;

namespace {

std::vector<Eigen::Vector3d> rotationVectors(std::mt19937_64& rng) {
  std::normal_distribution<double> n(0.0, 1.0);
  std::vector<Eigen::Vector3d> out;
  for (int k = 0; k < 200; ++k) {
    Eigen::Vector3d axis(n(rng), n(rng), n(rng));
    axis.normalize();
    std::uniform_real_distribution<double> u(0.0, M_PI);
    out.push_back(axis * u(rng));
  }
  for (double angle : {0.0, 1e-12, 1e-9, 1e-6, 1e-4, 1e-2, M_PI - 1e-2, M_PI - 1e-5, M_PI - 1e-8}) {
    Eigen::Vector3d axis(n(rng), n(rng), n(rng));
    out.push_back(axis.normalized() * angle);
  }
  return out;
}

}  // namespace

TEST(Se3, SkewIsCrossProduct) {
  const Eigen::Vector3d w(0.3, -1.2, 2.0), u(-0.7, 0.1, 0.4);
  EXPECT_LT((skew(w) * u - w.cross(u)).norm(), 1e-15);
}

TEST(Se3, ExpLogSO3RoundTripsEverywhere) {
  std::mt19937_64 rng(1);
  for (const auto& w : rotationVectors(rng)) {
    const Eigen::Matrix3d R = expSO3(w);
    EXPECT_TRUE(isRotation(R, 1e-12));
    const Eigen::Vector3d w2 = logSO3(R);
    if (w.norm() < M_PI - 1e-6) {
      EXPECT_LT((w2 - w).norm(), 1e-10 * std::max(1.0, w.norm())) << "angle " << w.norm();
    }
    // exp(log(R)) == R holds at every angle, including pi where the axis sign is ambiguous.
    EXPECT_LT((expSO3(w2) - R).cwiseAbs().maxCoeff(), 1e-12) << "angle " << w.norm();
    EXPECT_NEAR(rotationAngle(R), w.norm(), 1e-9);
  }
}

TEST(Se3, LogSO3IsAccurateForTinyAngles) {
  const Eigen::Vector3d w(3e-9, -1e-9, 2e-9);
  EXPECT_LT((logSO3(expSO3(w)) - w).norm(), 1e-22);
}

TEST(Se3, LogSO3HandlesExactlyPi) {
  const Eigen::Matrix3d R = Eigen::AngleAxisd(M_PI, Eigen::Vector3d(1, 2, 2).normalized()).toRotationMatrix();
  const Eigen::Vector3d w = logSO3(R);
  EXPECT_NEAR(w.norm(), M_PI, 1e-9);
  EXPECT_NEAR(std::abs(w.normalized().dot(Eigen::Vector3d(1, 2, 2).normalized())), 1.0, 1e-9);
}

TEST(Se3, ExpLogSE3RoundTrip) {
  std::mt19937_64 rng(2);
  std::normal_distribution<double> n(0.0, 1.0);
  for (const auto& w : rotationVectors(rng)) {
    Vector6d xi;
    xi << w, Eigen::Vector3d(n(rng), n(rng), n(rng));
    const Eigen::Isometry3d T = expSE3(xi);
    EXPECT_TRUE(isRotation(T.linear(), 1e-12));
    EXPECT_LT((expSE3(logSE3(T)).matrix() - T.matrix()).cwiseAbs().maxCoeff(), 1e-9) << "angle " << w.norm();
    if (w.norm() < M_PI - 1e-6) {
      EXPECT_LT((logSE3(T) - xi).norm(), 1e-8 * std::max(1.0, xi.norm())) << "angle " << w.norm();
    }
  }
}

TEST(Se3, ExpSE3MatchesMatrixExponentialSeries) {
  // expm of the 4x4 algebra element (Eq. 31) by its Taylor series, against the closed form.
  Vector6d xi;
  xi << 0.4, -0.3, 0.9, 0.2, -0.5, 0.7;
  Eigen::Matrix4d a = Eigen::Matrix4d::Zero();
  a.topLeftCorner<3, 3>() = skew(xi.head<3>());
  a.topRightCorner<3, 1>() = xi.tail<3>();
  Eigen::Matrix4d term = Eigen::Matrix4d::Identity(), sum = Eigen::Matrix4d::Identity();
  for (int k = 1; k < 40; ++k) {
    term = term * a / k;
    sum += term;
  }
  EXPECT_LT((expSE3(xi).matrix() - sum).cwiseAbs().maxCoeff(), 1e-12);
}

TEST(Se3, AdjointConjugatesTwists) {
  // Ad(T) xi == log(T exp(xi) T^-1), the identity behind Eq. 13.
  std::mt19937_64 rng(3);
  std::normal_distribution<double> n(0.0, 1.0);
  for (int k = 0; k < 200; ++k) {
    const Eigen::Isometry3d T = test::randomPose(rng);
    Vector6d xi;
    xi << 0.8 * Eigen::Vector3d(n(rng), n(rng), n(rng)).normalized() * std::abs(n(rng)),
        Eigen::Vector3d(n(rng), n(rng), n(rng));
    if (xi.head<3>().norm() > 3.0) continue;
    const Vector6d lhs = adjoint(T) * xi;
    const Vector6d rhs = logSE3(T * expSE3(xi) * T.inverse());
    EXPECT_LT((lhs - rhs).norm(), 1e-9);
  }
}

TEST(Se3, LeftJacobianIsTheDerivativeOfExp) {
  // Its definition: exp(w + dw) = exp(J_l(w) dw) exp(w) to first order, so column k of J_l(w) is the
  // derivative of log(exp(w + h e_k) exp(w)^T) at h = 0 (central differences). Angles on both sides of the
  // series branch (1e-4), large ones, and random axes.
  std::mt19937_64 rng(11);
  std::normal_distribution<double> normal(0.0, 1.0);
  for (double angle : {1e-7, 3e-5, 0.99e-4, 1.01e-4, 1e-3, 0.3, 1.5, 2.5, 3.0}) {
    for (int trial = 0; trial < 5; ++trial) {
      const Eigen::Vector3d w = Eigen::Vector3d(normal(rng), normal(rng), normal(rng)).normalized() * angle;
      const Eigen::Matrix3d R = expSO3(w);
      const double h = 1e-6;
      Eigen::Matrix3d numeric;
      for (int k = 0; k < 3; ++k) {
        const Eigen::Vector3d e = Eigen::Vector3d::Unit(k) * h;
        numeric.col(k) = (logSO3(expSO3(w + e) * R.transpose()) - logSO3(expSO3(w - e) * R.transpose())) / (2 * h);
      }
      EXPECT_LT((leftJacobianSO3(w) - numeric).cwiseAbs().maxCoeff(), 1e-8) << "angle " << angle;
    }
  }
}

TEST(Se3, CanonicalQuaternionHasNonNegativeScalar) {
  std::mt19937_64 rng(4);
  for (int k = 0; k < 100; ++k) {
    const Eigen::Matrix3d R = test::randomPose(rng).linear();
    const Eigen::Quaterniond q = canonicalQuaternion(R);
    EXPECT_GE(q.w(), 0.0);
    EXPECT_NEAR(q.norm(), 1.0, 1e-15);
    EXPECT_LT((q.toRotationMatrix() - R).cwiseAbs().maxCoeff(), 1e-12);
  }
}

TEST(Se3, PoseErrorFollowsEq27To29) {
  const Eigen::Isometry3d a = makePose(Eigen::Vector3d(0, 0, 0.1), Eigen::Vector3d(1, 2, 3));
  const Eigen::Isometry3d b = makePose(Eigen::Vector3d(0, 0, 0.3), Eigen::Vector3d(1, 2, 3.5));
  const PoseError e = poseError(a, b);
  EXPECT_NEAR(e.rotation_rad, 0.2, 1e-12);
  EXPECT_NEAR(e.translation, 0.5, 1e-12);
}

TEST(Se3, MeanPoseOfSymmetricSpreadIsCentre) {
  const Eigen::Isometry3d centre = makePose(Eigen::Vector3d(0.5, -0.2, 1.0), Eigen::Vector3d(0.1, 0.2, 0.3));
  std::vector<Eigen::Isometry3d> poses;
  for (int k = 0; k < 3; ++k) {
    Eigen::Vector3d d = Eigen::Vector3d::Zero();
    d(k) = 0.05;
    poses.push_back(centre * makePose(d, Eigen::Vector3d::Zero()));
    poses.push_back(centre * makePose(Eigen::Vector3d(-d), Eigen::Vector3d::Zero()));
  }
  EXPECT_POSE_NEAR(meanPose(poses), centre, 1e-6, 1e-12);
}

TEST(Se3, IsRotationRejectsBadMatrices) {
  Eigen::Matrix3d R = Eigen::Matrix3d::Identity();
  EXPECT_TRUE(isRotation(R));
  R(0, 0) = 1.01;
  EXPECT_FALSE(isRotation(R));
  EXPECT_FALSE(isRotation(-Eigen::Matrix3d::Identity()));  // det -1
  R = Eigen::Matrix3d::Identity();
  R(1, 2) = std::nan("");
  EXPECT_FALSE(isRotation(R));
}
