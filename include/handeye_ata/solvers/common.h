// Building blocks shared by several solvers.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <vector>

#include "handeye_ata/core/motions.h"

namespace handeye_ata {

/// Unit quaternion as [w, x, y, z] with w >= 0, the sign convention Eq. 7 needs (a0 and b0 must agree).
Eigen::Vector4d quaternionWXYZ(const Eigen::Matrix3d& R);

/// The 4x4 matrix of Eq. 8: K(a, b) x = 0 <=> a . x = x . b, for quaternions [w, x, y, z]
/// (a and b need not be unit: Eq. 16 uses it with pure quaternions).
Eigen::Matrix4d quaternionConstraint(const Eigen::Vector4d& a, const Eigen::Vector4d& b);

/// Rotation of the unit-norm eigenvector of M^T M with the smallest eigenvalue, read as [w, x, y, z]
/// (the last right singular vector of M).
Eigen::Matrix3d rotationFromNullVector(const Eigen::Matrix4d& MtM);

/// Least-squares translation of X given its rotation, from Eq. 6: (R_A - I) t_X = R_X t_B - t_A.
Eigen::Vector3d solveTranslation(const std::vector<Motion>& motions, const Eigen::Matrix3d& R_X);

/// A length scale of the data: RMS norm of the motions' translations (robot and camera), or 1 when
/// that is zero. Dividing length-valued equations by it makes a solver independent of the unit.
double motionLengthScale(const std::vector<Motion>& motions);

/// Throws HandEyeError when there are fewer than two motions.
void requireMotions(const std::vector<Motion>& motions, const char* method);

}  // namespace handeye_ata

namespace handeye_ata {

/// Hamilton product of quaternions stored as [w, x, y, z].
Eigen::Vector4d quaternionProduct(const Eigen::Vector4d& a, const Eigen::Vector4d& b);

/// Dual part q' = 1/2 (0, t) q of the unit dual quaternion of T, given its real part q = quaternionWXYZ.
Eigen::Vector4d dualPart(const Eigen::Isometry3d& T, const Eigen::Vector4d& q);

/// Translation t = 2 q' q* of the unit dual quaternion (q, q').
Eigen::Vector3d translationFromDual(const Eigen::Vector4d& q, const Eigen::Vector4d& q_dual);

}  // namespace handeye_ata
