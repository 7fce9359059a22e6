// SE(3) / SO(3) utilities on Eigen types (metres, radians).
//
// Twists are ordered [omega; v] as in the paper (Eq. 13): omega is the rotation part, v the translation
// part of the Lie algebra element (Eq. 32), so that expSE3(twist) is Eq. 31.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <cmath>
#include <vector>

namespace handeye_ata {

constexpr double kDegToRad = M_PI / 180.0;
constexpr double kRadToDeg = 180.0 / M_PI;

using Vector6d = Eigen::Matrix<double, 6, 1>;
using Matrix6d = Eigen::Matrix<double, 6, 6>;

/// [w]_x, the skew-symmetric matrix with skew(w) * u == w.cross(u).
Eigen::Matrix3d skew(const Eigen::Vector3d& w);

/// Rotation matrix of a rotation vector (Rodrigues), accurate near 0.
Eigen::Matrix3d expSO3(const Eigen::Vector3d& rotation_vector);

/// Rotation vector of a rotation matrix (Eqs. 33-34), accurate near 0 and near pi.
/// Near pi the axis sign is ambiguous; the returned vector has norm in [0, pi].
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R);

/// Rotation angle in [0, pi] of a rotation matrix, accurate near 0 and near pi.
double rotationAngle(const Eigen::Matrix3d& R);

/// The V matrix of Eq. 35 for a rotation vector (so that t = V v).
Eigen::Matrix3d leftJacobianSO3(const Eigen::Vector3d& rotation_vector);

/// expm of the 4x4 Lie algebra element (Eqs. 31-32) for twist [omega; v].
Eigen::Isometry3d expSE3(const Vector6d& twist);

/// Twist [omega; v] of a rigid transform (Eqs. 33-36).
Vector6d logSE3(const Eigen::Isometry3d& T);

/// 6x6 adjoint of T acting on twists [omega; v] (Eq. 13): Ad(T) * log(B) == log(T * B * T^-1).
Matrix6d adjoint(const Eigen::Isometry3d& T);

/// Builds an isometry from a rotation vector and a translation.
Eigen::Isometry3d makePose(const Eigen::Vector3d& rotation_vector, const Eigen::Vector3d& translation);

/// Builds an isometry from a quaternion (normalised here) and a translation.
Eigen::Isometry3d makePose(const Eigen::Quaterniond& q, const Eigen::Vector3d& translation);

/// Unit quaternion of a rotation with a non-negative scalar part (a canonical sign).
Eigen::Quaterniond canonicalQuaternion(const Eigen::Matrix3d& R);

/// Distance between two poses as the paper measures errors: Eq. 27 (translation, same unit as the
/// poses) and Eqs. 28-29 (rotation, radians).
struct PoseError {
  double rotation_rad = 0.0;
  double translation = 0.0;
};
PoseError poseError(const Eigen::Isometry3d& estimate, const Eigen::Isometry3d& truth);

/// The error of `pose` against `reference` with the error right-multiplied and split into rotation and translation:
/// [log(R_ref^T R); R_ref^T (t - t_ref)] (rad, same unit as the poses), so that pose ~ reference * [exp(w) | v].
/// The convention of a sample's camera_covariance (core/types.h) and of the detector's covariance.
Vector6d rightError(const Eigen::Isometry3d& reference, const Eigen::Isometry3d& pose);

/// Mean of rigid transforms: rotation by the quaternion average (principal eigenvector of sum q q^T,
/// the chordal L2 mean), translation by the arithmetic mean.
Eigen::Isometry3d meanPose(const std::vector<Eigen::Isometry3d>& poses);

/// Mean of rigid transforms that tolerates gross outliers: meanPose of the current inliers, then the poses
/// whose rotation or translation distance from it exceeds `threshold` times the median distance are left
/// out, three times over. `inliers` (optional) receives which poses the final mean used.
Eigen::Isometry3d robustMeanPose(const std::vector<Eigen::Isometry3d>& poses, double threshold = 3.0,
                                 std::vector<bool>* inliers = nullptr);

/// Median of a list of numbers (the upper median for an even count); 0 for an empty list.
double median(std::vector<double> values);

/// Largest |R^T R - I| entry and the determinant check: true when R is a rotation within tolerance.
bool isRotation(const Eigen::Matrix3d& R, double tolerance = 1e-6);

/// True when every entry of T's 3x4 block is finite.
bool isFinite(const Eigen::Isometry3d& T);

/// Largest translation of a pose the package accepts (files, messages, samples), in metres: a robot cell, a
/// camera and a target are far smaller, and beyond it the solvers' sums lose every digit (docs/file_formats.md).
constexpr double kMaxTranslationM = 1000.0;

/// A usable covariance: finite, symmetric (to 1e-9 of its largest entry) and positive definite.
bool isCovariance(const Matrix6d& C);
/// Finite, symmetric (as isCovariance) and positive semi-definite (eigenvalues above -1e-12 of the largest): a
/// sample covariance of few observations, which may be singular.
bool isPositiveSemidefinite(const Matrix6d& C);

}  // namespace handeye_ata
