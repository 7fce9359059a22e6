#include "handeye_ata/bench/datasets.h"

#include <yaml-cpp/yaml.h>

#include <algorithm>
#include <cmath>
#include <fstream>
#include <opencv2/core/persistence.hpp>
#include <sstream>

#include "handeye_ata/core/error.h"
#include "handeye_ata/core/pairing.h"
#include "handeye_ata/core/se3.h"
#include "handeye_ata/io/pose_csv.h"

namespace handeye_ata {
namespace bench {

namespace {

std::ifstream open(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw HandEyeError(path + ": cannot open");
  return in;
}

Eigen::Isometry3d fromRowMajor(const std::vector<double>& v, double scale) {
  Eigen::Matrix4d M;
  for (int r = 0; r < 4; ++r)
    for (int c = 0; c < 4; ++c) M(r, c) = v[4 * r + c];
  Eigen::Isometry3d T = Eigen::Isometry3d::Identity();
  // Orthonormalise: the files hold rotations rounded to a few digits.
  const Eigen::JacobiSVD<Eigen::Matrix3d> svd(M.topLeftCorner<3, 3>(), Eigen::ComputeFullU | Eigen::ComputeFullV);
  T.linear() = svd.matrixU() * svd.matrixV().transpose();
  T.translation() = M.topRightCorner<3, 1>() * scale;
  return T;
}

Eigen::Isometry3d readMatrix4(std::istream& in, double scale) {
  std::vector<double> v(16);
  for (auto& x : v) {
    if (!(in >> x)) throw HandEyeError("truncated 4x4 matrix");
  }
  return fromRowMajor(v, scale);
}

}  // namespace

Dataset loadTabbDs1(const std::string& dir) {
  Dataset d;
  d.name = "tabb_ds1";
  d.description = "Tabb & Ahmad Yousef DS1: Denso VS-6577, eye-in-hand, 88 poses";
  d.samples.setup = Setup::EyeInHand;
  d.samples.frames = {"base", "gripper", "camera", "camera_right", "board"};
  constexpr double kMm = 0.001;
  std::ifstream robot = open(dir + "/robot_cali.txt");
  int n = 0;
  robot >> n;
  std::ifstream cali = open(dir + "/cali.txt");
  int m = 0;
  cali >> m;
  if (n <= 0 || n != m) throw HandEyeError(dir + ": robot_cali.txt and cali.txt disagree on the number of poses");
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.stamp = i;
    s.base_T_effector = readMatrix4(robot, kMm).inverse();  // the file holds gripper_T_base
    std::string name;
    std::vector<double> K(9), R(9), t(3), dist(8);
    cali >> name;
    for (auto& x : K) cali >> x;
    for (auto& x : R) cali >> x;
    for (auto& x : t) cali >> x;
    for (auto& x : dist) cali >> x;
    if (!cali) throw HandEyeError(dir + "/cali.txt: truncated at pose " + std::to_string(i));
    std::vector<double> M = {R[0], R[1], R[2], t[0], R[3], R[4], R[5], t[1], R[6], R[7], R[8], t[2], 0, 0, 0, 1};
    s.camera_T_target = fromRowMajor(M, kMm);
    d.samples.samples.push_back(s);
    if (i == 0) {
      CameraModel cam;
      cam.width = 640;
      cam.height = 480;
      for (int r = 0; r < 3; ++r)
        for (int c = 0; c < 3; ++c) cam.K(r, c) = K[3 * r + c];
      cam.D = {dist[0], dist[1], dist[2], dist[3], dist[4]};
      d.samples.camera_info = cam;
    }
  }
  // The 8 x 6 chessboard of 28.5 mm squares: its 7 x 5 inner corners as the points that are projected for
  // the pixel errors (no detected corners come with the data, so the reference is the measured pose).
  for (int r = 0; r < 5; ++r)
    for (int c = 0; c < 7; ++c) d.samples.target_points.emplace_back(0.0285 * (c + 1), 0.0285 * (r + 1), 0.0);

  std::ifstream tr = open(dir + "/transformations.txt");
  std::string word;
  tr >> word;  // X
  const Eigen::Isometry3d X = readMatrix4(tr, kMm);
  tr >> word >> word;  // Z 0
  const Eigen::Isometry3d Z = readMatrix4(tr, kMm);
  d.reference_anchor_T_target = X.inverse();
  d.reference_parent_T_camera = Z.inverse();
  d.reference_note = "transformations.txt (Tabb's reprojection method): consistency 0.387775 deg, 342.789 mm^2";
  return d;
}

TabbConsistency tabbConsistency(const SampleSet& set, const Eigen::Isometry3d& parent_T_camera,
                                const Eigen::Isometry3d& anchor_T_target) {
  const Eigen::Isometry3d X = anchor_T_target.inverse(), Z = parent_T_camera.inverse();
  TabbConsistency c;
  for (const auto& s : set.samples) {
    const Eigen::Isometry3d A = s.camera_T_target, B = s.base_T_effector.inverse();
    const Eigen::Matrix3d E = (Z.linear() * B.linear()).transpose() * (A.linear() * X.linear());
    c.rotation_deg += rotationAngle(E) * kRadToDeg;
    c.translation_mm2 += ((A * X).translation() - (Z * B).translation()).squaredNorm() * 1e6;
  }
  c.rotation_deg /= set.samples.size();
  c.translation_mm2 /= set.samples.size();
  return c;
}

Dataset loadMoveitSamples(const std::string& dir) {
  Dataset d;
  d.name = "moveit_samples";
  d.description = "MoveIt Calibration solver test data: eye-to-hand, 50 poses";
  d.samples.setup = Setup::EyeOnBase;
  d.samples.frames = {"world", "eef", "sensor", "sensor_right", "object"};
  YAML::Node root;  // JSON is YAML
  try {
    root = YAML::LoadFile(dir + "/pose_samples.json");
  } catch (const YAML::Exception& e) {
    throw HandEyeError(dir + "/pose_samples.json: " + e.what());
  }
  for (size_t i = 0; i < root.size(); ++i) {
    auto matrix = [&](const YAML::Node& rows) {
      std::vector<double> v;
      for (size_t r = 0; r < 4; ++r)
        for (size_t c = 0; c < 4; ++c) v.push_back(rows[r][c].as<double>());
      return fromRowMajor(v, 1.0);
    };
    Sample s;
    s.stamp = static_cast<double>(i);
    s.base_T_effector = matrix(root[i][0]);
    s.camera_T_target = matrix(root[i][1]);
    d.samples.samples.push_back(s);
  }
  // MoveIt's test: t = (0.659, -0.249, 0.830), Eigen eulerAngles(0, 1, 2) = (0.230, -2.540, 1.950).
  Eigen::Isometry3d ref = Eigen::Isometry3d::Identity();
  ref.linear() =
      (Eigen::AngleAxisd(0.230, Eigen::Vector3d::UnitX()) * Eigen::AngleAxisd(-2.540, Eigen::Vector3d::UnitY()) *
       Eigen::AngleAxisd(1.950, Eigen::Vector3d::UnitZ()))
          .toRotationMatrix();
  ref.translation() = Eigen::Vector3d(0.659, -0.249, 0.830);
  d.reference_parent_T_camera = ref;
  d.reference_note =
      "MoveIt's test: camera in base t = (0.659, -0.249, 0.830) m, XYZ Euler (0.230, -2.540, 1.950) rad, 1 %";
  return d;
}

Dataset loadCamodocal(const std::string& dir) {
  Dataset d;
  d.name = "camodocal_example";
  d.description = "handeye_calib_camodocal example: eye-to-hand, AR marker on the effector, 42 poses";
  d.samples.setup = Setup::EyeOnBase;
  d.samples.frames = {"base_link", "ee_link", "camera_link", "camera_right", "ar_marker_0"};
  cv::FileStorage fs(dir + "/TransformPairsInput.yml", cv::FileStorage::READ);
  if (!fs.isOpened()) throw HandEyeError(dir + "/TransformPairsInput.yml: cannot open");
  const int n = static_cast<int>(fs["frameCount"]);
  auto read = [&](cv::FileStorage& f, const std::string& key) {
    cv::Mat M;
    f[key] >> M;
    if (M.rows != 4 || M.cols != 4) throw HandEyeError(dir + ": " + key + " is not a 4x4 matrix");
    std::vector<double> v;
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) v.push_back(M.at<double>(r, c));
    return fromRowMajor(v, 1.0);
  };
  for (int i = 0; i < n; ++i) {
    Sample s;
    s.stamp = i;
    s.base_T_effector = read(fs, "T1_" + std::to_string(i));
    s.camera_T_target = read(fs, "T2_" + std::to_string(i));
    d.samples.samples.push_back(s);
  }
  cv::FileStorage ref(dir + "/CalibratedTransform.yml", cv::FileStorage::READ);
  if (ref.isOpened()) {
    d.reference_anchor_T_target = read(ref, "ArmTipToMarkerTagTransform");
    d.reference_note = "CalibratedTransform.yml: ee_link -> marker t = (0.00785, 0.08353, -0.00872) m";
  }
  return d;
}

Dataset loadEthRobotArm(const std::string& dir, int stride, double time_offset_s, double max_gap_s) {
  Dataset d;
  d.name = "eth_robot_arm";
  d.description = "ETH ASL robot arm with SR300 IR camera: eye-in-hand, hand poses interpolated at camera stamps";
  d.samples.setup = Setup::EyeInHand;
  d.samples.frames = {"base_link", "sr300_hinge", "ir", "ir_right", "target"};
  const EthStreams streams = loadEthStreams(dir);
  const std::vector<Sample> all = pairStreams(streams.hand, streams.camera, time_offset_s, max_gap_s);
  for (size_t i = 0; i < all.size(); i += static_cast<size_t>(std::max(1, stride))) d.samples.samples.push_back(all[i]);
  d.reference_note = "no ground truth: judged by the spread of the target pose in the base frame";
  return d;
}

EthStreams loadEthStreams(const std::string& dir) {
  EthStreams s;
  s.hand = loadPoseCsv(dir + "/robot_arm_complete_bag_color_and_ir_base_link_sr300_hinge.csv");
  s.camera = loadPoseCsv(dir + "/robot_arm_complete_bag_color_and_ir_target_ir.csv", true);  // camera in target
  return s;
}

}  // namespace bench
}  // namespace handeye_ata
