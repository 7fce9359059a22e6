#include "handeye_ata/core/synthetic.h"

#include <algorithm>
#include <cmath>
#include <random>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/projection.h"
#include "handeye_ata/core/rcm_chain.h"
#include "handeye_ata/core/se3.h"

namespace handeye_ata {

namespace {

class Rng {
 public:
  explicit Rng(uint64_t seed) : engine_(seed) {}
  Eigen::Vector3d normal3(double sigma) {
    std::normal_distribution<double> n(0.0, 1.0);
    return sigma * Eigen::Vector3d(n(engine_), n(engine_), n(engine_));
  }
  double uniform(double lo, double hi) { return std::uniform_real_distribution<double>(lo, hi)(engine_); }
  double normal() { return std::normal_distribution<double>(0.0, 1.0)(engine_); }
  Eigen::Matrix3d randomRotation() {  // uniform on SO(3)
    std::normal_distribution<double> n(0.0, 1.0);
    Eigen::Quaterniond q(n(engine_), n(engine_), n(engine_), n(engine_));
    return q.normalized().toRotationMatrix();
  }
  // Eq. 26: T * [rodrigues(sigma_r v_r), sigma_t v_t]
  Eigen::Isometry3d corrupt(const Eigen::Isometry3d& T, double sigma_r_rad, double sigma_t) {
    return T * makePose(normal3(sigma_r_rad), normal3(sigma_t));
  }
  // A camera pose's noise in PnP's terms: rotation about the target's axes (sigma_normal about its z), right-
  // multiplied; translation on the camera's axes (sigma_axial along z), added.
  Eigen::Isometry3d corruptCamera(const Eigen::Isometry3d& T, double sigma_tilt_rad, double sigma_normal_rad,
                                  double sigma_lateral, double sigma_axial) {
    const Eigen::Vector3d w =
        normal3(1.0).cwiseProduct(Eigen::Vector3d(sigma_tilt_rad, sigma_tilt_rad, sigma_normal_rad));
    const Eigen::Vector3d t = normal3(1.0).cwiseProduct(Eigen::Vector3d(sigma_lateral, sigma_lateral, sigma_axial));
    Eigen::Isometry3d out = T;
    out.linear() = T.linear() * expSO3(w);
    out.translation() += t;
    return out;
  }

 private:
  std::mt19937_64 engine_;
};

// The options with the number of poses of the given robot poses, when there are; throws when they cannot be drawn.
SyntheticOptions checkedOptions(const SyntheticOptions& options) {
  SyntheticOptions o = options;
  if (!o.base_T_effector.empty()) {
    if (!o.anchor_T_target) throw HandEyeError("synthetic data with given robot poses needs anchor_T_target");
    o.num_poses = static_cast<int>(o.base_T_effector.size());
  }
  if (o.num_poses < 1) throw HandEyeError("synthetic data needs at least 1 pose");
  return o;
}

// A ground-truth hand-eye transform: any rotation, translation ~ N(0, 0.1 m) per axis.
Eigen::Isometry3d randomHandEye(Rng* rng) {
  Eigen::Isometry3d parent_T_camera = Eigen::Isometry3d::Identity();
  parent_T_camera.linear() = rng->randomRotation();
  parent_T_camera.translation() = rng->normal3(0.1);
  return parent_T_camera;
}

// The robot poses' distribution: free motions about a nominal pose, or pivoting about a remote centre of motion
// drawn where the nominal pose would be (the nominal pose is then the chain's at rest, rcm_insertion_m deep).
class RobotMotion {
 public:
  RobotMotion(const SyntheticOptions& o, Rng* rng) : o_(o), rng_(rng) {
    base_T_effector0_.linear() = rng->randomRotation();
    base_T_effector0_.translation() = Eigen::Vector3d(0.4, 0.0, 0.3) + rng->normal3(0.05);
    if (o.remote_centre) {
      rcm_.base_T_rcm = base_T_effector0_;
      base_T_effector0_ = rcm_.forward(Vector4d(0.0, 0.0, o.rcm_insertion_m, 0.0));
    }
  }
  const Eigen::Isometry3d& nominal() const { return base_T_effector0_; }
  // A robot pose of the distribution.
  Eigen::Isometry3d draw() const {
    if (!o_.remote_centre) {
      return Eigen::Isometry3d(base_T_effector0_ * makePose(rng_->normal3(o_.motion_rotation_deg * kDegToRad),
                                                            rng_->normal3(o_.motion_translation_m)));
    }
    const Eigen::Vector3d angles = rng_->normal3(o_.motion_rotation_deg * kDegToRad);
    const double insertion = o_.rcm_insertion_m + o_.motion_translation_m * rng_->normal();
    return rcm_.forward(Vector4d(angles(0), angles(1), insertion, angles(2)));
  }

 private:
  const SyntheticOptions& o_;
  Rng* rng_;
  Eigen::Isometry3d base_T_effector0_ = Eigen::Isometry3d::Identity();
  RcmChain rcm_;
};

// The target's pose in the anchor frame: in front of the camera (optical axis +z) at the nominal robot pose, or the
// given one (the draws are made either way, so that the rest of the data does not depend on it).
Eigen::Isometry3d targetPose(const SyntheticOptions& o, const Eigen::Isometry3d& base_T_effector0,
                             const Eigen::Isometry3d& parent_T_camera, Rng* rng) {
  Eigen::Isometry3d camera_T_target0 = Eigen::Isometry3d::Identity();
  camera_T_target0.linear() = expSO3(Eigen::Vector3d(M_PI, 0.0, 0.0) + rng->normal3(0.1));
  camera_T_target0.translation() = Eigen::Vector3d(0.0, 0.0, o.target_distance_m) + rng->normal3(0.01);
  return !o.base_T_effector.empty() ? *o.anchor_T_target
                                    : anchorTParent(o.setup, base_T_effector0) * parent_T_camera * camera_T_target0;
}

// Each pose's true sample (Eq. 25) and the noisy one (Eq. 26; the camera poses' noise in PnP's terms when asked).
void addSamples(const SyntheticOptions& o, const RobotMotion& motion, Rng* rng, SyntheticData* d) {
  const bool given_poses = !o.base_T_effector.empty();
  const Eigen::Isometry3d right_T_left = o.left_T_right.inverse();
  const bool pnp_noise = o.camera_noise_axial_m || o.camera_noise_normal_deg;
  auto noisyCamera = [&](const Eigen::Isometry3d& T) {
    const double tilt = o.camera_noise_rotation_deg * kDegToRad, lateral = o.camera_noise_translation_m;
    if (!pnp_noise) return rng->corrupt(T, tilt, lateral);
    return rng->corruptCamera(T, tilt, o.camera_noise_normal_deg.value_or(o.camera_noise_rotation_deg) * kDegToRad,
                              lateral, o.camera_noise_axial_m.value_or(lateral));
  };
  for (int i = 0; i < o.num_poses; ++i) {
    Sample truth;
    truth.stamp = static_cast<double>(i);
    truth.base_T_effector = given_poses ? o.base_T_effector[static_cast<size_t>(i)] : motion.draw();
    // Eq. 25 (written for both setups through anchor_T_parent).
    truth.camera_T_target =
        d->parent_T_camera.inverse() * anchorTParent(o.setup, truth.base_T_effector).inverse() * d->anchor_T_target;
    if (o.stereo) truth.camera_right_T_target = right_T_left * truth.camera_T_target;

    Sample noisy = truth;
    noisy.base_T_effector =
        rng->corrupt(truth.base_T_effector, o.robot_noise_rotation_deg * kDegToRad, o.robot_noise_translation_m);
    noisy.camera_T_target = noisyCamera(truth.camera_T_target);
    if (o.stereo) noisy.camera_right_T_target = noisyCamera(*truth.camera_right_T_target);
    d->truth.push_back(truth);
    d->samples.samples.push_back(noisy);
  }
}

// Outliers: `corrupted` samples, chosen by the seed, get another robot pose of the motion distribution.
void corruptRobotPoses(const SyntheticOptions& o, const RobotMotion& motion, Rng* rng, SyntheticData* d) {
  if (o.corrupted > o.num_poses) throw HandEyeError("cannot corrupt more samples than there are");
  std::vector<int> order(o.num_poses);
  for (int i = 0; i < o.num_poses; ++i) order[i] = i;
  for (int k = 0; k < o.corrupted; ++k) {
    const int pick = k + static_cast<int>(rng->uniform(0.0, 1.0) * (o.num_poses - k)) % (o.num_poses - k);
    std::swap(order[k], order[pick]);
    const int i = order[k];
    d->samples.samples[i].base_T_effector = motion.draw();
    d->corrupted.push_back(i);
  }
  std::sort(d->corrupted.begin(), d->corrupted.end());
}

// The corners' camera model: 640 x 480, plumb_bob.
CameraModel cornersCamera() {
  CameraModel m;
  m.width = 640;
  m.height = 480;
  m.K << 800.0, 0.0, 320.0, 0.0, 800.0, 240.0, 0.0, 0.0, 1.0;
  m.D = {-0.1, 0.05, 0.001, -0.001, 0.0};
  return m;
}

// The camera model (the same for the right camera), the target grid centred on the target's origin, and each
// sample's corners: projected from its noisy camera pose, or from the true one with pixel noise.
void addCorners(const SyntheticOptions& o, Rng* rng, SyntheticData* d) {
  const CameraModel m = cornersCamera();
  d->samples.camera_info = m;
  if (o.stereo) d->samples.camera_info_right = m;
  for (int r = 0; r < o.target_rows; ++r) {
    for (int c = 0; c < o.target_cols; ++c) {
      d->samples.target_points.emplace_back(o.target_square_m * (c - 0.5 * (o.target_cols - 1)),
                                            o.target_square_m * (r - 0.5 * (o.target_rows - 1)), 0.0);
    }
  }
  auto corners = [&](const Eigen::Isometry3d& measured, const Eigen::Isometry3d& truth) {
    if (o.pixel_noise_px <= 0.0) return projectTarget(m, measured, d->samples.target_points);
    std::vector<Eigen::Vector2d> c = projectTarget(m, truth, d->samples.target_points);
    for (auto& p : c) p += o.pixel_noise_px * Eigen::Vector2d(rng->normal(), rng->normal());
    return c;
  };
  bool inside = true;
  auto seen = [&](const std::vector<Eigen::Vector2d>& c) {
    for (const auto& p : c)
      inside = inside && p.allFinite() && p.x() >= 0 && p.y() >= 0 && p.x() <= m.width - 1 && p.y() <= m.height - 1;
  };
  for (size_t i = 0; i < d->samples.samples.size(); ++i) {
    Sample& s = d->samples.samples[i];
    s.corners = corners(s.camera_T_target, d->truth[i].camera_T_target);
    seen(s.corners);
    if (o.stereo) {
      s.corners_right = corners(*s.camera_right_T_target, *d->truth[i].camera_right_T_target);
      seen(s.corners_right);
    }
  }
  if (!inside) {
    // The motions took the target out of the 640 x 480 image (the protocol does not aim the camera):
    // the model says its size is unknown, so that the set stays a valid samples file.
    for (auto* info : {&d->samples.camera_info, &d->samples.camera_info_right}) {
      if (*info) (*info)->width = (*info)->height = 0;
    }
  }
}

}  // namespace

SyntheticData generateSynthetic(const SyntheticOptions& options) {
  const SyntheticOptions o = checkedOptions(options);
  Rng rng(o.seed);
  SyntheticData d;
  d.parent_T_camera = o.parent_T_camera ? *o.parent_T_camera : randomHandEye(&rng);
  d.left_T_right = o.left_T_right;
  // Nominal robot pose and a target in front of the camera (optical axis +z) at that pose.
  const RobotMotion motion(o, &rng);
  d.anchor_T_target = targetPose(o, motion.nominal(), d.parent_T_camera, &rng);
  d.samples.setup = o.setup;
  if (o.stereo) {
    d.samples.left_T_right =
        rng.corrupt(o.left_T_right, o.stereo_noise_rotation_deg * kDegToRad, o.stereo_noise_translation_m);
  }
  addSamples(o, motion, &rng, &d);
  corruptRobotPoses(o, motion, &rng, &d);
  if (o.pixels) addCorners(o, &rng, &d);
  return d;
}

}  // namespace handeye_ata
