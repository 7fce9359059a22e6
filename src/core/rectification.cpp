#include "handeye_ata/core/rectification.h"

#include "handeye_ata/core/se3.h"

namespace handeye_ata {

std::optional<Eigen::Isometry3d> leftTRightFromRectification(const Eigen::Matrix3d& R1, const Eigen::Matrix3d& R2,
                                                             const Eigen::Matrix<double, 3, 4>& P2, std::string* why) {
  const auto fail = [&](const std::string& reason) -> std::optional<Eigen::Isometry3d> {
    if (why) *why = reason;
    return std::nullopt;
  };
  if (!isRotation(R1, 1e-5)) return fail("the left rectification matrix R is not a rotation");
  if (!isRotation(R2, 1e-5)) return fail("the right rectification matrix R is not a rotation");
  const Eigen::Matrix3d K = P2.leftCols<3>();
  if (!(K(0, 0) > 0.0) || !(K(1, 1) > 0.0) || K(1, 0) != 0.0 || K(2, 0) != 0.0 || K(2, 1) != 0.0 || K(2, 2) != 1.0) {
    return fail("the right projection matrix P is not [fx', 0, cx', Tx; 0, fy', cy', Ty; 0, 0, 1, 0]");
  }
  const Eigen::Vector3d p = P2.col(3);
  if (!p.allFinite() || p.isZero(0.0)) {
    return fail("the right projection matrix P has no baseline (Tx = Ty = 0: a left or uncalibrated camera)");
  }
  const Eigen::Vector3d t = K.triangularView<Eigen::Upper>().solve(p);  // left rectified origin, right rectified frame
  Eigen::Isometry3d left_T_right = Eigen::Isometry3d::Identity();
  left_T_right.linear() = R1.transpose() * R2;
  left_T_right.translation() = -R1.transpose() * t;
  return left_T_right;
}

}  // namespace handeye_ata
