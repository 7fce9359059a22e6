// Target detection and pose (src/detection/detector.cpp) on rendered images from known poses: accuracy over
// distances and obliquities through a distorted lens, partial AprilTag boards, board orientation, every
// rejection reason, bad images, and the detector settings file.
#include <gtest/gtest.h>
#include <yaml-cpp/yaml.h>

#include <Eigen/Cholesky>
#include <Eigen/Eigenvalues>
#include <cstdio>
#include <opencv2/imgproc.hpp>

#include "detection_test_util.h"
#include "handeye_ata/core/error.h"

using namespace handeye_ata;
using namespace handeye_ata::test;

namespace {

struct Sweep {
  double max_translation_mm = 0.0, max_rotation_deg = 0.0, sum_translation_mm = 0.0, sum_rotation_deg = 0.0;
  int views = 0;
  void add(const PoseError& e) {
    max_translation_mm = std::max(max_translation_mm, e.translation * 1000.0);
    max_rotation_deg = std::max(max_rotation_deg, deg(e.rotation_rad));
    sum_translation_mm += e.translation * 1000.0;
    sum_rotation_deg += deg(e.rotation_rad);
    ++views;
  }
};

// Error bounds, set from measurements (fixed seeds; printed by the test) with margin: measured at most
// 0.083 mm and 0.092 deg on tilted views, 0.26 deg on face-on ones. "Face-on" views (tilt under 15 deg) of
// these small targets at 0.3 m leave their tilt poorly determined (the image barely changes with it), so they
// get their own rotation bound.
struct Bounds {
  double translation_mm, rotation_deg, face_on_rotation_deg;
  double max_tilt_far_deg;      // tilts beyond which the pattern is too small to detect at the farthest distance
  double max_distance_m = 0.3;  // the farthest of the distances 0.1, 0.2, 0.3 m swept
};

void accuracySweep(const Target& target, const Bounds& bounds) {
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(target, testRenderOptions());
  const TargetDetector detector(target);
  std::mt19937_64 rng(11);
  std::uniform_real_distribution<double> u(0.0, 1.0);
  for (double z : {0.1, 0.2, 0.3}) {
    if (z > bounds.max_distance_m + 1e-9) continue;
    Sweep sweep, face_on;
    int min_tags = target.cols * target.rows;
    for (double tilt : {0.0, 20.0, 40.0, 55.0}) {
      if (z > bounds.max_distance_m - 0.05 && tilt > bounds.max_tilt_far_deg) continue;
      for (int k = 0; k < 4; ++k) {
        Eigen::Isometry3d truth;
        do {  // random axis, roll and offset, with the whole board in view
          const Eigen::Vector3d centre(0.15 * z * (u(rng) - 0.5), 0.15 * z * (u(rng) - 0.5), z);
          truth = viewOf(target, centre, tilt, 360.0 * u(rng), 360.0 * u(rng));
        } while (!patternInView(target, truth, camera));
        const Detection d = detector.detect(renderer.render(camera, truth, 100 + k), camera);
        ASSERT_TRUE(d.ok()) << toString(target.type) << " z " << z << " tilt " << tilt << ": " << d.reason;
        // Every chessboard corner; most of the grid's tags and half the ChArUco corners (the pose uses what is seen;
        // OpenCV decodes most markers of 1 mm cells at 0.2 m, 2.5-3 px per cell, not always all).
        if (target.type == TargetType::Chessboard) {
          ASSERT_EQ(d.corners, target.pointCount());
        } else if (target.type == TargetType::AprilTagGrid) {
          ASSERT_GE(d.tags, 8) << "z " << z << " tilt " << tilt;
        } else {
          ASSERT_GE(d.corners, 6) << "z " << z << " tilt " << tilt;
        }
        min_tags = std::min(min_tags, d.tags);
        // Obliquity: the true normal against the true line of sight to the corners.
        Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
        for (const auto& X : d.target_points) centroid += truth * Eigen::Vector3d(X.x, X.y, X.z) / d.corners;
        EXPECT_NEAR(d.obliquity_deg, deg(std::acos(truth.linear().col(2).dot(centroid.normalized()))),
                    tilt < 15.0 ? bounds.face_on_rotation_deg : 0.5);
        EXPECT_LT(d.rms_px, target.type == TargetType::Charuco ? 0.3 : 0.2);
        const PoseError e = poseError(d.camera_T_target, truth);
        (tilt < 15.0 ? face_on : sweep).add(e);
        EXPECT_LT(e.translation * 1000.0, bounds.translation_mm) << "z " << z << " tilt " << tilt;
        EXPECT_LT(deg(e.rotation_rad), tilt < 15.0 ? bounds.face_on_rotation_deg : bounds.rotation_deg)
            << "z " << z << " tilt " << tilt;
      }
    }
    std::printf(
        "[ measured ] %s at %.1f m: tilted 20 deg or more: translation mean %.3f max %.3f mm, rotation mean "
        "%.4f max %.4f deg; face-on: translation max %.3f mm, rotation max %.4f deg%s\n",
        toString(target.type).c_str(), z, sweep.sum_translation_mm / sweep.views, sweep.max_translation_mm,
        sweep.sum_rotation_deg / sweep.views, sweep.max_rotation_deg, face_on.max_translation_mm,
        face_on.max_rotation_deg,
        target.type != TargetType::AprilTagGrid
            ? ""
            : ("; fewest tags decoded " + std::to_string(min_tags) + " of " + std::to_string(target.cols * target.rows))
                  .c_str());
  }
}

}  // namespace

TEST(DetectorAccuracy, ChessboardThroughDistortedLens) { accuracySweep(smallChessboard(), {0.25, 0.15, 0.5, 55.0}); }

// AprilTags need about 2 px per cell to decode: at 0.3 m and 55 deg this grid's cells are 1.7 px across the
// tilt and only a few tags decode, so the sweep stops at 40 deg there.
TEST(DetectorAccuracy, AprilTagGridThroughDistortedLens) { accuracySweep(smallGrid(), {0.25, 0.15, 0.5, 40.0}); }

// ChArUco markers of 1 mm cells (DICT_4X4_50 on 6 mm) decode to about 0.25 m, not always all of them; the sweep
// stops at 0.2 m and 20 deg of tilt there. There the corners' white margins (3 px) bound cornerSubPix's window, their
// noise is about the chessboard's (0.05-0.1 px, measured against their true projections), but 6-24 corners span at most
// half the chessboard's extent: the tilt of a face-on view is poorly determined (measured up to 1.3 deg; its covariance
// says so, DetectorCovariance), a tilted view's within 0.2 deg.
TEST(DetectorAccuracy, CharucoThroughDistortedLens) { accuracySweep(smallCharuco(), {0.25, 0.3, 2.0, 20.0, 0.2}); }

TEST(DetectorAccuracy, ClassicChessboardDetectorToo) {
  DetectorOptions o;
  o.chessboard_sb = false;
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0.01, -0.01, 0.2), 30.0, 70.0, 15.0);
  const Detection d = TargetDetector(t, o).detect(TargetRenderer(t, testRenderOptions()).render(camera, truth), camera);
  ASSERT_TRUE(d.ok()) << d.reason;
  const PoseError e = poseError(d.camera_T_target, truth);
  EXPECT_LT(e.translation, 0.0005);
  EXPECT_LT(deg(e.rotation_rad), 0.1);
}

TEST(DetectorOrientation, ChessboardTurnedAnyWayGivesItsOwnFrame) {
  // The board looks almost the same turned by 180 deg: the colours of the squares must decide.
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  for (double roll : {0.0, 90.0, 180.0, 270.0, 135.0}) {
    const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0, 0, 0.17), 25.0, 30.0, roll);
    const Detection d = detector.detect(renderer.render(camera, truth), camera);
    ASSERT_TRUE(d.ok()) << "roll " << roll << ": " << d.reason;
    EXPECT_LT(deg(poseError(d.camera_T_target, truth).rotation_rad), 0.1) << "roll " << roll;
    // Every detected corner was matched to its own target point: the point, projected from the true pose,
    // lands on the pixel the detector gave for it (a board read turned by 180 deg would put corner 0 on
    // the opposite corner of the grid, a whole board away).
    ASSERT_EQ(d.image_points.size(), d.target_points.size());
    const std::vector<cv::Point2d> expected = projectTargetPoints(d.target_points, truth, camera);
    double worst_px = 0.0;
    for (size_t k = 0; k < expected.size(); ++k)
      worst_px = std::max(worst_px, cv::norm(expected[k] - d.image_points[k]));
    EXPECT_LT(worst_px, 0.5) << "roll " << roll;
  }
}

TEST(DetectorOrientation, SymmetricChessboardGivesOneOfItsTwoReadingsAndTheTurn) {
  // 8 x 6 inner corners look the same turned by 180 deg: the detector reports one reading, with its corners on
  // their own points, and the turn to the other; the true pose is one of the two.
  const Target t = parseTarget("type: chessboard\ncols: 8\nrows: 6\nsquare_size: 0.008\n", "8x6");
  const Eigen::Isometry3d turn = targetTurn(t);
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  int as_true = 0, as_turned = 0;
  for (double roll : {0.0, 90.0, 180.0, 270.0, 135.0, 315.0}) {
    const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0, 0, 0.17), 25.0, 30.0, roll);
    const Detection d = detector.detect(renderer.render(camera, truth), camera);
    ASSERT_TRUE(d.ok()) << "roll " << roll << ": " << d.reason;
    ASSERT_TRUE(d.target_T_turned.has_value()) << "roll " << roll;
    EXPECT_LT(((*d.target_T_turned).matrix() - turn.matrix()).norm(), 1e-12);
    const double e_true = deg(poseError(d.camera_T_target, truth).rotation_rad);
    const double e_turned = deg(poseError(d.camera_T_target * turn, truth).rotation_rad);
    EXPECT_LT(std::min(e_true, e_turned), 0.1) << "roll " << roll;
    (e_true < e_turned ? as_true : as_turned) += 1;
    // The corners are the reported reading's points: projected from the pose the detector gave, each lands on
    // its pixel.
    const std::vector<cv::Point2d> expected = projectTargetPoints(d.target_points, d.camera_T_target, camera);
    double worst_px = 0.0;
    for (size_t k = 0; k < expected.size(); ++k)
      worst_px = std::max(worst_px, cv::norm(expected[k] - d.image_points[k]));
    EXPECT_LT(worst_px, 0.5) << "roll " << roll;
  }
  EXPECT_EQ(as_true + as_turned, 6);
  // A board with one reading is not marked.
  const Target odd = smallChessboard();
  const Eigen::Isometry3d truth = viewOf(odd, Eigen::Vector3d(0, 0, 0.17), 25.0, 30.0, 0.0);
  const Detection d =
      TargetDetector(odd).detect(TargetRenderer(odd, testRenderOptions()).render(camera, truth), camera);
  ASSERT_TRUE(d.ok()) << d.reason;
  EXPECT_FALSE(d.target_T_turned.has_value());
}

TEST(DetectorOrientation, AprilTagGridTurnedAnyWay) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  for (double roll : {0.0, 90.0, 180.0, 270.0}) {
    const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0, 0, 0.15), 25.0, 30.0, roll);
    const Detection d = detector.detect(renderer.render(camera, truth), camera);
    ASSERT_TRUE(d.ok()) << "roll " << roll << ": " << d.reason;
    EXPECT_EQ(d.tags, 12);
    EXPECT_LT(deg(poseError(d.camera_T_target, truth).rotation_rad), 0.1) << "roll " << roll;
  }
}

TEST(DetectorPartial, AprilTagGridPartlyOutOfViewAndOccluded) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  // Close enough that the board overflows the image on the right.
  const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0.035, 0.0, 0.1), 20.0, 90.0, 0.0);
  ASSERT_FALSE(patternInView(t, truth, camera));
  cv::Mat image = renderer.render(camera, truth);
  const Detection d = TargetDetector(t).detect(image, camera);
  ASSERT_TRUE(d.ok()) << d.reason;
  EXPECT_GT(d.tags, 2);
  EXPECT_LT(d.tags, 12);
  EXPECT_EQ(d.corners, 4 * d.tags);
  const PoseError e = poseError(d.camera_T_target, truth);
  EXPECT_LT(e.translation, 0.0005);
  EXPECT_LT(deg(e.rotation_rad), 0.1);

  // Cover the tags of the first column: they must be missing from the result, the rest still gives the pose.
  const std::vector<cv::Point2d> col0 = projectTargetPoints(
      {cv::Point3d(-0.002, -0.002, 0), cv::Point3d(t.tag_size + 0.0015, t.rows * t.tagPitch(), 0)}, truth, camera);
  cv::rectangle(image, cv::Point(col0[0]), cv::Point(col0[1]), cv::Scalar(128), cv::FILLED);
  const Detection occluded = TargetDetector(t).detect(image, camera);
  ASSERT_TRUE(occluded.ok()) << occluded.reason;
  EXPECT_EQ(occluded.tags, d.tags - t.rows);
  for (int id : occluded.point_ids) EXPECT_NE((id / 4) % t.cols, 0) << "tag index " << id / 4;
  EXPECT_LT(poseError(occluded.camera_T_target, truth).translation, 0.0005);
}

TEST(DetectorOrientation, CharucoTurnedAnyWayGivesItsOwnFrame) {
  const Target t = smallCharuco();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  for (double roll : {0.0, 90.0, 180.0, 270.0, 135.0}) {
    const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0, 0, 0.15), 25.0, 30.0, roll);
    const Detection d = detector.detect(renderer.render(camera, truth), camera);
    ASSERT_TRUE(d.ok()) << "roll " << roll << ": " << d.reason;
    EXPECT_GE(d.tags, t.markerCount() - 2) << "roll " << roll;
    EXPECT_GE(d.corners, 16) << "roll " << roll;
    EXPECT_LT(deg(poseError(d.camera_T_target, truth).rotation_rad), 0.15) << "roll " << roll;
    // Corner id k is the ChArUco corner at ((k % 4 + 1) s, (k / 4 + 1) s).
    for (size_t i = 0; i < d.point_ids.size(); ++i) {
      const int k = d.point_ids[i];
      EXPECT_EQ(d.target_points[i], cv::Point3d((k % 4 + 1) * t.square_size, (k / 4 + 1) * t.square_size, 0.0));
    }
  }
}

TEST(DetectorPartial, CharucoPartlyCoveredGivesTheCornersBetweenTheMarkersSeen) {
  const Target t = smallCharuco();
  const PinholeCamera camera = testCamera();
  const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0.0, 0.0, 0.14), 20.0, 60.0, 10.0);
  cv::Mat image = TargetRenderer(t, testRenderOptions()).render(camera, truth);
  // Cover the board's two top rows of squares (and their markers 0..4).
  const std::vector<cv::Point2d> top =
      projectTargetPoints({cv::Point3d(-0.004, -0.004, 0), cv::Point3d(t.cols * t.square_size + 0.004, -0.004, 0),
                           cv::Point3d(t.cols * t.square_size + 0.004, 2 * t.square_size - 0.0005, 0),
                           cv::Point3d(-0.004, 2 * t.square_size - 0.0005, 0)},
                          truth, camera);
  std::vector<cv::Point> quad;
  for (const auto& p : top) quad.emplace_back(p);
  cv::fillConvexPoly(image, quad, cv::Scalar(128));
  const Detection d = TargetDetector(t).detect(image, camera);
  ASSERT_TRUE(d.ok()) << d.reason;
  EXPECT_EQ(d.tags, t.markerCount() - 5);
  // Corner row r lies between square rows r and r + 1, which hold its two neighbouring markers: rows 0 and 1 have
  // at most one marker seen, so only corner rows 2..5 are used (16 corners, ids 8..23).
  for (int id : d.point_ids) EXPECT_GE(id / 4, 2) << "corner " << id;
  EXPECT_EQ(d.corners, 16);
  const PoseError e = poseError(d.camera_T_target, truth);
  EXPECT_LT(e.translation, 0.0005);
  EXPECT_LT(deg(e.rotation_rad), 0.15);
  DetectorOptions one;
  one.charuco_min_markers = 1;
  EXPECT_GE(TargetDetector(t, one).detect(image, camera).corners, d.corners);
}

TEST(DetectorRejects, TooFewTagsForMinTags) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const Eigen::Isometry3d truth = viewOf(t, Eigen::Vector3d(0.035, 0.0, 0.1), 20.0, 90.0, 0.0);
  const cv::Mat image = TargetRenderer(t, testRenderOptions()).render(camera, truth);
  const int seen = TargetDetector(t).detect(image, camera).tags;
  DetectorOptions o;
  o.min_tags = seen + 1;
  const Detection d = TargetDetector(t, o).detect(image, camera);
  EXPECT_EQ(d.status, DetectionStatus::TooFewCorners);
  EXPECT_FALSE(d.ok());
  EXPECT_NE(d.reason.find("min_tags is " + std::to_string(seen + 1)), std::string::npos) << d.reason;
  o.min_tags = 13;
  EXPECT_THROW(TargetDetector(t, o), HandEyeError);  // more than the board has
}

TEST(DetectorRejects, NoTarget) {
  const PinholeCamera camera = testCamera();
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(120));
  cv::randn(blank, 120, 10);
  for (const Target& t : {smallChessboard(), smallGrid(), smallCharuco()}) {
    const Detection d = TargetDetector(t).detect(blank, camera);
    EXPECT_EQ(d.status, DetectionStatus::NoTarget);
    EXPECT_FALSE(d.has_pose);
    EXPECT_FALSE(d.reason.empty());
  }
  // The other target type in view is no target either.
  const Eigen::Isometry3d view = viewOf(smallGrid(), Eigen::Vector3d(0, 0, 0.15), 10, 0, 0);
  const cv::Mat tags = TargetRenderer(smallGrid()).render(camera, view);
  EXPECT_EQ(TargetDetector(smallChessboard()).detect(tags, camera).status, DetectionStatus::NoTarget);
  // Tags of another board (other ids) are not this board.
  Target other = smallGrid();
  other.first_id = 50;
  const Detection d = TargetDetector(other).detect(tags, camera);
  EXPECT_EQ(d.status, DetectionStatus::NoTarget);
  EXPECT_NE(d.reason.find("12 tags not on this board"), std::string::npos) << d.reason;
  // A ChArUco board of another dictionary, or other ids, is not this board.
  const Target charuco = smallCharuco();
  const cv::Mat board = TargetRenderer(charuco).render(camera, viewOf(charuco, Eigen::Vector3d(0, 0, 0.15), 10, 0, 0));
  ASSERT_TRUE(TargetDetector(charuco).detect(board, camera).ok());
  Target other_dictionary = charuco;
  other_dictionary.dictionary = "DICT_5X5_50";
  EXPECT_EQ(TargetDetector(other_dictionary).detect(board, camera).status, DetectionStatus::NoTarget);
  Target other_ids = charuco;
  other_ids.first_id = 20;
  const Detection c = TargetDetector(other_ids).detect(board, camera);
  EXPECT_EQ(c.status, DetectionStatus::NoTarget);
  EXPECT_NE(c.reason.find("no marker of the board (DICT_4X4_50 ids 20..36)"), std::string::npos) << c.reason;
}

TEST(DetectorRejects, ReprojectionRmsOverThreshold) {
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const cv::Mat image = TargetRenderer(t, testRenderOptions()).render(camera, viewOf(t, {0, 0, 0.15}, 30, 0, 0));
  DetectorOptions o;
  o.max_rms_px = 0.001;
  const Detection d = TargetDetector(t, o).detect(image, camera);
  EXPECT_EQ(d.status, DetectionStatus::RmsTooHigh);
  EXPECT_TRUE(d.has_pose);
  EXPECT_NE(d.reason.find("exceeds max_rms_px 0.001"), std::string::npos) << d.reason;
  // A wrong camera model shows as a high RMS with the default threshold too: corners through another lens.
  PinholeCamera wrong = camera;
  wrong.D = {0.3, 0.0, 0.0, 0.0, 0.0};
  const Detection w = TargetDetector(t).detect(
      TargetRenderer(t, testRenderOptions()).render(camera, viewOf(t, {0.02, 0.015, 0.12}, 40, 30, 0)), wrong);
  EXPECT_EQ(w.status, DetectionStatus::RmsTooHigh) << w.reason << " rms " << w.rms_px;
}

TEST(DetectorRejects, TargetTooOblique) {
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const cv::Mat image = TargetRenderer(t, testRenderOptions()).render(camera, viewOf(t, {0, 0, 0.18}, 58, 0, 0));
  EXPECT_TRUE(TargetDetector(t).detect(image, camera).ok());  // default max_obliquity_deg 65
  DetectorOptions o;
  o.max_obliquity_deg = 45.0;
  const Detection d = TargetDetector(t, o).detect(image, camera);
  EXPECT_EQ(d.status, DetectionStatus::TooOblique);
  EXPECT_NEAR(d.obliquity_deg, 58.0, 2.0);
  EXPECT_NE(d.reason.find("more than max_obliquity_deg 45.0"), std::string::npos) << d.reason;
}

TEST(DetectorRejects, TooFewPointsForPnp) {
  Detection d;
  d.image_points = {{1, 1}, {2, 2}, {3, 1}};
  d.target_points = {{0, 0, 0}, {1, 0, 0}, {0, 1, 0}};
  estimatePose(d, testCamera(), DetectorOptions());
  EXPECT_EQ(d.status, DetectionStatus::TooFewCorners);
  EXPECT_FALSE(d.has_pose);
}

TEST(DetectorInput, BadImagesThrowWithAReason) {
  const TargetDetector detector(smallChessboard());
  const PinholeCamera camera = testCamera();
  const auto message = [&](const cv::Mat& image) { return thrownMessage([&] { detector.detect(image, camera); }); };
  EXPECT_EQ(message(cv::Mat()), "empty image");
  EXPECT_NE(message(cv::Mat(480, 640, CV_16UC1, cv::Scalar(0))).find("not 8-bit"), std::string::npos);
  EXPECT_NE(message(cv::Mat(240, 320, CV_8UC1, cv::Scalar(0))).find("image is 320 x 240 px but the camera"),
            std::string::npos);
  EXPECT_NE(message(cv::Mat(480, 640, CV_8UC2, cv::Scalar(0))).find("2 channels"), std::string::npos);
}

TEST(DetectorInput, TinyImagesAreNoTargetNotACrash) {
  // libapriltag itself crashes on images of 1 or 2 rows.
  for (const Target& t : {smallChessboard(), smallGrid(), smallCharuco()}) {
    for (const cv::Size size : {cv::Size(1, 1), cv::Size(2, 2), cv::Size(100, 1), cv::Size(3, 100), cv::Size(15, 15)}) {
      const PinholeCamera camera = makePinholeCamera(size.width, size.height, 10, 10, 0, 0);
      DetectorOptions o;
      o.quad_decimate = 2.0;
      for (const DetectorOptions& options : {DetectorOptions(), o}) {
        const Detection d = TargetDetector(t, options).detect(cv::Mat(size, CV_8UC1, cv::Scalar(100)), camera);
        EXPECT_EQ(d.status, DetectionStatus::NoTarget) << size;
      }
    }
  }
}

TEST(DetectorInput, ColourImagesGiveTheSamePose) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const cv::Mat gray = TargetRenderer(t, testRenderOptions()).render(camera, viewOf(t, {0, 0, 0.15}, 30, 10, 0));
  cv::Mat bgr, bgra;
  cv::cvtColor(gray, bgr, cv::COLOR_GRAY2BGR);
  cv::cvtColor(gray, bgra, cv::COLOR_GRAY2BGRA);
  const TargetDetector detector(t);
  const Detection a = detector.detect(gray, camera), b = detector.detect(bgr, camera);
  const Detection c = detector.detect(bgra, camera);
  ASSERT_TRUE(a.ok() && b.ok() && c.ok());
  EXPECT_LT(poseError(a.camera_T_target, b.camera_T_target).translation, 1e-9);
  EXPECT_LT(poseError(a.camera_T_target, c.camera_T_target).translation, 1e-9);
}

TEST(DetectorInput, RectifiedImagesGivePosesInTheCameraFrame) {
  // A stereo-rectified camera: the image frame is turned by R against the camera frame.
  // The pinhole model of rectified images (ros/camera_models.h): P's 3 x 3, no distortion, camera_R_image = R^T.
  PinholeCamera rectified = makePinholeCamera(640, 480, 580.0, 580.0, 319.5, 239.5);
  rectified.camera_R_image = expSO3(Eigen::Vector3d(0.02, -0.03, 0.01)).transpose();
  const Target t = smallChessboard();
  const Eigen::Isometry3d truth = viewOf(t, {0.005, 0, 0.16}, 30, 50, 5);  // camera_T_target
  const cv::Mat image = TargetRenderer(t, testRenderOptions()).render(rectified, truth);
  const Detection d = TargetDetector(t).detect(image, rectified);
  ASSERT_TRUE(d.ok()) << d.reason;
  EXPECT_LT(poseError(d.camera_T_target, truth).translation, 0.0005);
  EXPECT_LT(deg(poseError(d.camera_T_target, truth).rotation_rad), 0.1);
  // The detected corners reproject through the same model.
  const std::vector<cv::Point2d> p = projectTargetPoints(d.target_points, d.camera_T_target, rectified);
  for (size_t i = 0; i < p.size(); ++i) EXPECT_LT(cv::norm(p[i] - d.image_points[i]), 0.5);
}

TEST(DetectorDrawing, DebugImageShowsCornersAndAxes) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const cv::Mat gray = TargetRenderer(t).render(camera, viewOf(t, {0, 0, 0.15}, 20, 10, 0));
  const Detection d = TargetDetector(t).detect(gray, camera);
  const cv::Mat drawn = drawDetection(gray, d, camera, t);
  ASSERT_EQ(drawn.type(), CV_8UC3);
  ASSERT_EQ(drawn.size(), gray.size());
  // The x axis is drawn red from the origin.
  const std::vector<cv::Point2d> p = projectTargetPoints({{0.5 * t.tag_size, 0, 0}}, d.camera_T_target, camera);
  const cv::Vec3b c = drawn.at<cv::Vec3b>(cv::Point(p[0]));
  EXPECT_GT(c[2], 200);
  EXPECT_LT(c[1], 100);
}

TEST(DetectorOptionsFile, ShippedConfigParsesAndTyposFail) {
  const DetectorOptions o = loadDetectorOptions(packageDir() + "/config/target_detector.yaml");
  const DetectorOptions defaults;
  // The documented defaults are the code's defaults.
  EXPECT_EQ(o.max_rms_px, defaults.max_rms_px);
  EXPECT_EQ(o.max_obliquity_deg, defaults.max_obliquity_deg);
  EXPECT_EQ(o.chessboard_sb, defaults.chessboard_sb);
  EXPECT_EQ(o.chessboard_sb_accuracy, defaults.chessboard_sb_accuracy);
  EXPECT_EQ(o.chessboard_fast_check, defaults.chessboard_fast_check);
  EXPECT_EQ(o.chessboard_quick, defaults.chessboard_quick);
  EXPECT_EQ(o.track, defaults.track);
  EXPECT_EQ(o.subpix_window_px, defaults.subpix_window_px);
  EXPECT_EQ(o.chessboard_search_width_px, defaults.chessboard_search_width_px);
  EXPECT_EQ(o.min_tags, defaults.min_tags);
  EXPECT_EQ(o.max_hamming, defaults.max_hamming);
  EXPECT_EQ(o.quad_decimate, defaults.quad_decimate);
  EXPECT_EQ(o.tag_edge_refine, defaults.tag_edge_refine);
  EXPECT_EQ(o.tag_edge_reach_px, defaults.tag_edge_reach_px);
  EXPECT_EQ(o.charuco_min_markers, defaults.charuco_min_markers);
  const auto error = [](const std::string& yaml) {
    return thrownMessage([&] { parseDetectorOptions(YAML::Load(yaml), "d.yaml"); });
  };
  EXPECT_NE(error("max_rms: 1").find("d.yaml: detection.max_rms: unknown key"), std::string::npos);
  EXPECT_NE(error("max_rms_px: -1").find("must be positive"), std::string::npos);
  EXPECT_NE(error("max_obliquity_deg: 95").find("at most 90"), std::string::npos);
  EXPECT_NE(error("max_hamming: 3").find("0, 1 or 2"), std::string::npos);
  EXPECT_NE(error("chessboard_sb: maybe").find("expected true or false"), std::string::npos);
  EXPECT_NE(error("[1]").find("expected a mapping"), std::string::npos);
  EXPECT_NE(error("charuco_min_markers: 3").find("must be 1 or 2"), std::string::npos);
  EXPECT_NE(error("quad_decimate: 0.5").find("must be 0 (automatic) or at least 1"), std::string::npos);
  EXPECT_NE(error("track: sometimes").find("d.yaml: detection.track: expected true or false"), std::string::npos);
  EXPECT_EQ(parseDetectorOptions(YAML::Load("min_tags: 3\nquad_decimate: 2"), "d").min_tags, 3);
  const DetectorOptions set = parseDetectorOptions(YAML::Load("track: false\nchessboard_quick: false"), "d");
  EXPECT_FALSE(set.track);
  EXPECT_FALSE(set.chessboard_quick);
}

TEST(DetectorAccuracy, LargeImagesSearchedScaledDownRefinedAtFullSize) {
  // 1280 x 960 is wider than chessboard_search_width_px (1000): the board is found in a scaled-down copy and
  // its corners refined at full size, which must not cost accuracy.
  const Target t = smallChessboard();
  const PinholeCamera camera = makePinholeCamera(1280, 960, 1200, 1200, 639.5, 479.5, {-0.2, 0.05, 0, 0, 0});
  RenderOptions ro = testRenderOptions();
  ro.blur_sigma_px = 2.0;
  ro.supersample = 2;
  const Eigen::Isometry3d truth = viewOf(t, {0.01, 0.005, 0.25}, 35, 110, 20);
  const cv::Mat image = TargetRenderer(t, ro).render(camera, truth);
  DetectorOptions full;
  full.chessboard_search_width_px = 0;
  const Detection scaled = TargetDetector(t).detect(image, camera);
  const Detection direct = TargetDetector(t, full).detect(image, camera);
  ASSERT_TRUE(scaled.ok()) << scaled.reason;
  ASSERT_TRUE(direct.ok()) << direct.reason;
  EXPECT_LT(poseError(scaled.camera_T_target, truth).translation, 0.00025);
  EXPECT_LT(deg(poseError(scaled.camera_T_target, truth).rotation_rad), 0.15);
  EXPECT_LT(poseError(scaled.camera_T_target, direct.camera_T_target).translation, 0.00002);
}

namespace {

double worstCornerDifference(const Detection& a, const Detection& b) {
  EXPECT_EQ(a.point_ids, b.point_ids);
  double worst = 0.0;
  for (size_t i = 0; i < a.image_points.size() && i < b.image_points.size(); ++i) {
    worst = std::max(worst, cv::norm(a.image_points[i] - b.image_points[i]));
  }
  return worst;
}

// Mean distance of the detected corners from their true projections (px).
double meanCornerError(const Detection& d, const Eigen::Isometry3d& truth, const PinholeCamera& camera) {
  const std::vector<cv::Point2d> expected = projectTargetPoints(d.target_points, truth, camera);
  double sum = 0.0;
  for (size_t k = 0; k < expected.size(); ++k) sum += cv::norm(expected[k] - d.image_points[k]);
  return sum / std::max<size_t>(1, expected.size());
}

}  // namespace

TEST(DetectorChessboardFinders, EachFinderGivesTheSameRefinedCorners) {
  // The quick finder (global thresholds), findChessboardCornersSB and the classic finder with its adaptive threshold
  // start cornerSubPix from different corners; refined, they agree far below the corners' noise.
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  DetectorOptions sb, classic;
  sb.chessboard_quick = false;
  classic.chessboard_quick = false;
  classic.chessboard_sb = false;
  for (const Eigen::Isometry3d& truth :
       {viewOf(t, {0.01, -0.01, 0.2}, 30.0, 70.0, 15.0), viewOf(t, {-0.01, 0.005, 0.12}, 45.0, 200.0, 100.0)}) {
    const cv::Mat image = renderer.render(camera, truth);
    const Detection quick = TargetDetector(t).detect(image, camera);
    ASSERT_TRUE(quick.ok()) << quick.reason;
    for (const DetectorOptions& o : {sb, classic}) {
      const Detection d = TargetDetector(t, o).detect(image, camera);
      ASSERT_TRUE(d.ok()) << d.reason;
      EXPECT_LT(worstCornerDifference(quick, d), 0.005);
    }
    EXPECT_LT(poseError(quick.camera_T_target, truth).translation, 0.0005);
  }
}

TEST(DetectorTracking, ChessboardFoundInTheTrackedRegionAsTheWholeSearchFindsIt) {
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  // Far (small in the image) and off to one side, so that the other side is out of its tracked region.
  const Eigen::Isometry3d here = viewOf(t, {0.06, 0.04, 0.3}, 30.0, 40.0, 10.0);
  ASSERT_TRUE(patternInView(t, here, camera));
  TargetTrack track;
  const Detection first = detector.detect(renderer.render(camera, here, 1), camera, track);
  ASSERT_TRUE(first.ok()) << first.reason;
  EXPECT_FALSE(first.tracked);  // nothing to track yet: the whole image
  ASSERT_TRUE(track.valid);
  EXPECT_GT(track.spacing_px, 10.0);
  // The next image, the board moved a little: found in the tracked region, with the whole search's corners.
  const Eigen::Isometry3d moved = viewOf(t, {0.062, 0.041, 0.3}, 31.0, 40.0, 11.0);
  const cv::Mat next = renderer.render(camera, moved, 2);
  const Detection tracked = detector.detect(next, camera, track);
  ASSERT_TRUE(tracked.ok()) << tracked.reason;
  EXPECT_TRUE(tracked.tracked);
  EXPECT_LT(worstCornerDifference(tracked, detector.detect(next, camera)), 0.005);
  EXPECT_LT(poseError(tracked.camera_T_target, moved).translation, 0.001);
  // The board jumped elsewhere: not in the region, found by the whole search.
  const Eigen::Isometry3d elsewhere = viewOf(t, {-0.06, -0.04, 0.3}, 20.0, 120.0, 60.0);
  ASSERT_TRUE(patternInView(t, elsewhere, camera));
  const Detection jumped = detector.detect(renderer.render(camera, elsewhere, 3), camera, track);
  ASSERT_TRUE(jumped.ok()) << jumped.reason;
  EXPECT_FALSE(jumped.tracked);
  EXPECT_LT(poseError(jumped.camera_T_target, elsewhere).translation, 0.001);
  // No board: the track is dropped, the next image searched whole.
  const Detection none = detector.detect(cv::Mat(480, 640, CV_8UC1, cv::Scalar(120)), camera, track);
  EXPECT_EQ(none.status, DetectionStatus::NoTarget);
  EXPECT_FALSE(track.valid);
  // track: false searches the whole image every time.
  DetectorOptions off;
  off.track = false;
  TargetTrack unused;
  const TargetDetector untracked(t, off);
  untracked.detect(next, camera, unused);
  EXPECT_FALSE(untracked.detect(next, camera, unused).tracked);
}

TEST(DetectorTracking, AprilTagGridFoundInTheTrackedRegionWithAllItsTags) {
  const Target t = smallGrid();
  const PinholeCamera camera = testCamera();
  const TargetRenderer renderer(t, testRenderOptions());
  const TargetDetector detector(t);
  const Eigen::Isometry3d truth = viewOf(t, {0.005, 0.0, 0.12}, 25.0, 60.0, 5.0);
  TargetTrack track;
  const Detection first = detector.detect(renderer.render(camera, truth, 1), camera, track);
  ASSERT_TRUE(first.ok()) << first.reason;
  ASSERT_TRUE(track.valid);
  EXPECT_EQ(track.tags, 12);
  cv::Mat next = renderer.render(camera, truth, 2);
  const Detection tracked = detector.detect(next, camera, track);
  const Detection whole = detector.detect(next, camera);
  ASSERT_TRUE(tracked.ok()) << tracked.reason;
  EXPECT_TRUE(tracked.tracked);
  EXPECT_EQ(tracked.tags, 12);
  // The region is searched decimated as its tags' cells allow, the whole image at full resolution (640 px wide);
  // the corners are refined at full resolution either way and agree within a small part of their noise.
  EXPECT_LT(worstCornerDifference(tracked, whole), 0.05);
  EXPECT_LT(poseError(tracked.camera_T_target, truth).translation, 0.0005);
  // A tag covered: the region holds fewer tags than the previous image, so the whole image is searched (which finds
  // no more here, but the answer is the whole search's).
  const std::vector<cv::Point2d> tag0 = projectTargetPoints(
      {cv::Point3d(-0.002, -0.002, 0), cv::Point3d(t.tag_size + 0.0015, t.tag_size + 0.0015, 0)}, truth, camera);
  cv::rectangle(next, cv::Point(tag0[0]), cv::Point(tag0[1]), cv::Scalar(128), cv::FILLED);
  const Detection covered = detector.detect(next, camera, track);
  ASSERT_TRUE(covered.ok()) << covered.reason;
  EXPECT_EQ(covered.tags, 11);
  EXPECT_FALSE(covered.tracked);
  EXPECT_EQ(track.tags, 11);
}

TEST(DetectorAccuracy, HighDefinitionCornersRefinedWithAWindowScaledToTheImage) {
  // 1920 x 1080 with the blur of the same optics (3 px): the refinement's window grows with the width; a 5 px window
  // left these corners 0.15-0.3 px off their true projections (measured), the scaled one 0.03-0.06 px.
  const Target t = smallChessboard();
  const PinholeCamera camera = makePinholeCamera(1920, 1080, 1800, 1800, 959.5, 539.5, {-0.2, 0.05, 0, 0, 0});
  RenderOptions ro = testRenderOptions();
  ro.blur_sigma_px = 3.0;
  ro.supersample = 2;
  const TargetRenderer renderer(t, ro);
  DetectorOptions fixed;
  fixed.subpix_window_px = 2;  // 2 px at 640 wide: 6 px here, about what 5 px was without the scaling
  for (const Eigen::Isometry3d& truth :
       {viewOf(t, {0.005, 0.0, 0.25}, 30.0, 20.0, 10.0), viewOf(t, {-0.005, 0.003, 0.3}, 40.0, 250.0, 80.0)}) {
    ASSERT_TRUE(patternInView(t, truth, camera));
    const cv::Mat image = renderer.render(camera, truth);
    const Detection d = TargetDetector(t).detect(image, camera);
    ASSERT_TRUE(d.ok()) << d.reason;
    const double scaled = meanCornerError(d, truth, camera);
    const double small = meanCornerError(TargetDetector(t, fixed).detect(image, camera), truth, camera);
    std::printf("[ measured ] 1920 x 1080 mean corner error %.3f px (6 px window: %.3f px)\n", scaled, small);
    EXPECT_LT(scaled, 0.08);
    EXPECT_LT(scaled, 0.6 * small);
  }
}

namespace {

// Eigenvalues of the observed covariance whitened by the predicted one: all 1 when they agree.
Vector6d whitenedEigenvalues(const Matrix6d& observed, const Matrix6d& predicted) {
  const Eigen::LLT<Matrix6d> llt(predicted);
  const Matrix6d L_inv = llt.matrixL().solve(Matrix6d::Identity());
  const Matrix6d W = L_inv * observed * L_inv.transpose();
  return Eigen::SelfAdjointEigenSolver<Matrix6d>(0.5 * (W + W.transpose())).eigenvalues();
}

struct Scatter {
  Matrix6d observed = Matrix6d::Zero();   // about the truth
  Matrix6d predicted = Matrix6d::Zero();  // mean of the detector's covariances
  double sigma_px = 0.0;                  // mean pixel noise the detector estimated
};

}  // namespace

// The covariance against a Monte Carlo of the same view with Gaussian noise on the corners: the poses' scatter
// about the truth, in the target frame, must be what the detector predicts, axis by axis and in every direction
// (a covariance on the camera's axes, or from OpenCV's rotation-vector parametrisation unconverted, fails this on
// the tilted, rolled, off-centre views).
TEST(DetectorCovariance, MatchesTheScatterOfPosesFromNoisyCorners) {
  const PinholeCamera camera = testCamera();
  const Target t = smallChessboard();
  std::vector<cv::Point3d> points;
  for (int r = 0; r < t.rows; ++r)
    for (int c = 0; c < t.cols; ++c) {
      const Eigen::Vector3d X = chessboardCorner(t, c, r);
      points.emplace_back(X.x(), X.y(), X.z());
    }
  const double noise_px = 0.3;
  const int trials = 4000;
  for (const auto& view : {viewOf(t, {0.02, -0.01, 0.18}, 40, 30, 70), viewOf(t, {-0.01, 0.0, 0.25}, 10, 100, 200)}) {
    const std::vector<cv::Point2d> clean = projectTargetPoints(points, view, camera);
    std::mt19937_64 rng(7);
    std::normal_distribution<double> noise(0.0, noise_px);
    Scatter s;
    for (int k = 0; k < trials; ++k) {
      Detection d;
      d.target_points = points;
      for (const auto& p : clean) d.image_points.emplace_back(p.x + noise(rng), p.y + noise(rng));
      estimatePose(d, camera, DetectorOptions());
      ASSERT_TRUE(d.has_pose && d.covariance);
      const Vector6d e = rightError(view, d.camera_T_target);
      s.observed += e * e.transpose() / trials;
      s.predicted += *d.covariance / trials;
      s.sigma_px += d.sigma_px / trials;
    }
    EXPECT_NEAR(s.sigma_px, noise_px, 0.01 * noise_px);
    const Vector6d w = whitenedEigenvalues(s.observed, s.predicted);
    std::printf(
        "[ measured ] whitened scatter eigenvalues %.3f .. %.3f; sigma rotation %.4f deg, translation "
        "[%.4f %.4f %.4f] mm\n",
        w.minCoeff(), w.maxCoeff(), std::sqrt(s.predicted.topLeftCorner<3, 3>().trace() / 3) * kRadToDeg,
        std::sqrt(s.predicted(3, 3)) * 1e3, std::sqrt(s.predicted(4, 4)) * 1e3, std::sqrt(s.predicted(5, 5)) * 1e3);
    EXPECT_GT(w.minCoeff(), 0.88);
    EXPECT_LT(w.maxCoeff(), 1.12);
    for (int i = 0; i < 6; ++i) EXPECT_NEAR(s.observed(i, i) / s.predicted(i, i), 1.0, 0.1) << "axis " << i;
  }
}

// The same on rendered images (blur and intensity noise, each image its own noise): the detected poses' errors
// are as large as the covariances the detector gives them say, within what 60 images can tell. The error about
// the truth, not the scatter about the mean: the corners' residuals the covariance comes from hold the
// deterministic part of their errors too (for the AprilTag grid's edge-fitted corners most of it), which the
// pose has in every image alike.
TEST(DetectorCovariance, MatchesTheScatterOnRenderedImages) {
  const PinholeCamera camera = testCamera();
  for (const Target& t : {smallChessboard(), smallGrid(), smallCharuco()}) {
    RenderOptions ro = testRenderOptions();
    ro.noise_sigma = 6.0;  // enough that the noise, not the rendering's own small bias, moves the corners
    const TargetRenderer renderer(t, ro);
    const TargetDetector detector(t);
    const Eigen::Isometry3d view = viewOf(t, {0.005, 0.004, 0.16}, 30, 40, 20);
    const int images = 60;
    std::vector<Vector6d> errors;
    Matrix6d predicted = Matrix6d::Zero();
    for (int k = 0; k < images; ++k) {
      const Detection d = detector.detect(renderer.render(camera, view, 500 + k), camera);
      ASSERT_TRUE(d.ok() && d.covariance) << d.reason;
      errors.push_back(rightError(view, d.camera_T_target));
      predicted += *d.covariance / images;
    }
    Vector6d mean = Vector6d::Zero();
    for (const auto& e : errors) mean += e / images;
    Matrix6d observed = Matrix6d::Zero(), about_truth = Matrix6d::Zero();
    for (const auto& e : errors) {
      observed += (e - mean) * (e - mean).transpose() / (images - 1);
      about_truth += e * e.transpose() / images;
    }
    // Mean squared Mahalanobis distance of the scatter under the prediction: 6 when they agree.
    const double mahalanobis2 = (predicted.inverse() * observed).trace();
    const double truth2 = (predicted.inverse() * about_truth).trace();
    const Vector6d w = whitenedEigenvalues(observed, predicted);
    std::printf(
        "[ measured ] %s: mean squared Mahalanobis distance (6 expected) of the errors %.2f, of their scatter "
        "%.2f (whitened eigenvalues %.2f .. %.2f)\n",
        toString(t.type).c_str(), truth2, mahalanobis2, w.minCoeff(), w.maxCoeff());
    EXPECT_GT(truth2, 6.0 / 2.0);
    EXPECT_LT(truth2, 6.0 * 2.0);
    if (t.type != TargetType::AprilTagGrid) {  // chessboard and ChArUco corners: errors mostly random
      EXPECT_GT(mahalanobis2, 6.0 / 2.0);
      EXPECT_LT(mahalanobis2, 6.0 * 2.0);
    }
  }
}

TEST(DetectorCovariance, ViewingRayIsTheLeastCertainTranslation) {
  // A face-on board far away: its distance is far less certain than its position across the image, and on the
  // target frame's axes the distance is along z (the board's normal, here the viewing ray).
  const Target t = smallChessboard();
  const PinholeCamera camera = testCamera();
  const Eigen::Isometry3d view = viewOf(t, {0.0, 0.0, 0.25}, 0, 0, 35);
  const Detection d = TargetDetector(t).detect(TargetRenderer(t, testRenderOptions()).render(camera, view), camera);
  ASSERT_TRUE(d.ok() && d.covariance) << d.reason;
  const Matrix6d& C = *d.covariance;
  EXPECT_GT(C(5, 5), 20.0 * C(3, 3));
  EXPECT_GT(C(5, 5), 20.0 * C(4, 4));
  EXPECT_GT(d.sigma_px, 0.0);
  EXPECT_LT(d.sigma_px, 0.2);
  // A detection without a pose has no covariance.
  cv::Mat blank(480, 640, CV_8UC1, cv::Scalar(120));
  EXPECT_FALSE(TargetDetector(t).detect(blank, camera).covariance.has_value());
}
