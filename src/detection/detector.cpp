#include "handeye_ata/detection/detector.h"

#include <yaml-cpp/yaml.h>

#include <Eigen/Eigenvalues>
#include <cmath>
#include <map>
#include <opencv2/aruco.hpp>
#include <opencv2/calib3d.hpp>
#include <opencv2/core/eigen.hpp>
#include <opencv2/imgproc.hpp>
#include <optional>
#include <sstream>

extern "C" {
#include <apriltag/apriltag.h>
}

#include "apriltag_family.h"
#include "aruco_dictionary.h"
#include "handeye_ata/core/error.h"
#include "handeye_ata/core/se3.h"
#include "yaml_fields.h"

namespace handeye_ata {

using namespace detail;

namespace {

std::string fixed(double v, int digits) {
  std::ostringstream s;
  s.setf(std::ios::fixed);
  s.precision(digits);
  s << v;
  return s.str();
}

cv::Mat toGray(const cv::Mat& image, const PinholeCamera& camera) {
  if (image.empty()) throw HandEyeError("empty image");
  if (image.depth() != CV_8U) throw HandEyeError("image is not 8-bit (convert it to mono8 or bgr8)");
  if (image.cols != camera.width || image.rows != camera.height) {
    throw HandEyeError("image is " + std::to_string(image.cols) + " x " + std::to_string(image.rows) +
                       " px but the camera calibration is for " + std::to_string(camera.width) + " x " +
                       std::to_string(camera.height) + " px");
  }
  cv::Mat gray;
  switch (image.channels()) {
    case 1:
      gray = image;
      break;
    case 3:
      cv::cvtColor(image, gray, cv::COLOR_BGR2GRAY);
      break;
    case 4:
      cv::cvtColor(image, gray, cv::COLOR_BGRA2GRAY);
      break;
    default:
      throw HandEyeError("image has " + std::to_string(image.channels()) + " channels (1, 3 or 4 expected)");
  }
  return gray;
}

// Pose of the target in the image's frame (rectified frame for rectified images) as rvec, tvec.
void toRvecTvec(const Eigen::Isometry3d& image_T_target, cv::Mat& rvec, cv::Mat& tvec) {
  cv::Mat R;
  cv::eigen2cv(Eigen::Matrix3d(image_T_target.linear()), R);
  cv::Rodrigues(R, rvec);
  cv::eigen2cv(Eigen::Vector3d(image_T_target.translation()), tvec);
}

double meanIntensity(const cv::Mat& gray, const cv::Point2d& p) {
  cv::Mat patch;
  cv::getRectSubPix(gray, cv::Size(3, 3), cv::Point2f(static_cast<float>(p.x), static_cast<float>(p.y)), patch, CV_32F);
  return cv::mean(patch)[0];
}

// OpenCV returns the cols x rows grid row by row, but which corner comes first depends on how the board lies
// in the image. Reorder to the target frame's convention (target.h): x along a row, y down the columns, seen
// from the printed side (the x-to-y turn is clockwise in the image, whose y points down), and the square
// diagonally inside the origin black. The handedness fixes mirror orders; the colours fix the 180 deg turn when
// cols + rows is odd. When it is even, both orders pass the colour test (the board is symmetric): the one
// OpenCV gave is kept and the detection says it has a second reading.
std::vector<cv::Point2f> orderChessboard(const std::vector<cv::Point2f>& found, const Target& t, const cv::Mat& gray) {
  const int C = t.cols, R = t.rows;
  std::vector<cv::Point2f> p = found;
  const auto at = [&](int c, int r) -> cv::Point2f& { return p[r * C + c]; };
  const cv::Point2f ex = at(C - 1, 0) - at(0, 0), ey = at(0, R - 1) - at(0, 0);
  if (ex.x * ey.y - ex.y * ey.x < 0) {  // mirrored: reverse each row
    for (int r = 0; r < R; ++r) std::reverse(p.begin() + r * C, p.begin() + (r + 1) * C);
  }
  // Quad (i, j) between corners (i, j) and (i+1, j+1) is square (i+1, j+1): black when i + j is even.
  double black = 0.0, white = 0.0;
  for (int j = 0; j + 1 < R; ++j) {
    for (int i = 0; i + 1 < C; ++i) {
      const cv::Point2f m = (at(i, j) + at(i + 1, j) + at(i, j + 1) + at(i + 1, j + 1)) * 0.25f;
      ((i + j) % 2 == 0 ? black : white) += meanIntensity(gray, m);
    }
  }
  if (black > white) std::reverse(p.begin(), p.end());  // turned by 180 deg
  return p;
}

double bilinear(const cv::Mat& gray, const cv::Point2d& q) {
  const int x = std::min(static_cast<int>(q.x), gray.cols - 2), y = std::min(static_cast<int>(q.y), gray.rows - 2);
  const double fx = q.x - x, fy = q.y - y;
  const uint8_t* r0 = gray.ptr<uint8_t>(y);
  const uint8_t* r1 = gray.ptr<uint8_t>(y + 1);
  return (1 - fy) * ((1 - fx) * r0[x] + fx * r0[x + 1]) + fy * ((1 - fx) * r1[x] + fx * r1[x + 1]);
}

// A camera's ideal (undistorted) pixels, where a tag's edges are straight, and its image pixels.
class IdealPixels {
 public:
  explicit IdealPixels(const PinholeCamera& camera) : K_(camera.K), D_(camera.D, true) {
    Eigen::Matrix3d k;
    for (int i = 0; i < 3; ++i)
      for (int j = 0; j < 3; ++j) k(i, j) = camera.K(i, j);
    Kinv_ = k.inverse();
  }
  // Image pixel -> ideal pixel.
  std::vector<cv::Point2d> undistort(const std::vector<cv::Point2d>& raw) const {
    std::vector<cv::Point2d> ideal;
    cv::undistortPoints(raw, ideal, K_, D_, cv::noArray(), K_,
                        cv::TermCriteria(cv::TermCriteria::COUNT + cv::TermCriteria::EPS, 50, 1e-10));
    return ideal;
  }
  // Ideal pixel -> image pixel through the distortion model.
  std::vector<cv::Point2d> distort(const std::vector<cv::Point2d>& pts) const {
    std::vector<cv::Point3d> rays;
    for (const auto& p : pts) {
      const Eigen::Vector3d r = Kinv_ * Eigen::Vector3d(p.x, p.y, 1.0);
      rays.emplace_back(r.x() / r.z(), r.y() / r.z(), 1.0);
    }
    std::vector<cv::Point2d> out;
    cv::projectPoints(rays, cv::Vec3d(0, 0, 0), cv::Vec3d(0, 0, 0), K_, D_, out);
    return out;
  }

 private:
  const cv::Mat K_, D_;
  Eigen::Matrix3d Kinv_;
};

// The ink level: thin black rings lose contrast to blur, so take it from the whole tag's darkest pixels (the 2 %
// quantile inside its quad). None when the quad covers too few pixels.
std::optional<double> tagInkLevel(const cv::Mat& gray, const cv::Point2d corners[4]) {
  std::vector<cv::Point> quad;
  for (int k = 0; k < 4; ++k) {
    quad.emplace_back(cv::Point(static_cast<int>(corners[k].x), static_cast<int>(corners[k].y)));
  }
  const cv::Rect box = cv::boundingRect(quad) & cv::Rect(0, 0, gray.cols, gray.rows);
  if (box.area() < 16) return std::nullopt;
  cv::Mat mask(box.size(), CV_8U, cv::Scalar(0));
  for (auto& q : quad) q -= box.tl();
  cv::fillConvexPoly(mask, quad, cv::Scalar(255));
  std::vector<uint8_t> values;
  for (int y = 0; y < box.height; ++y)
    for (int x = 0; x < box.width; ++x)
      if (mask.at<uint8_t>(y, x)) values.push_back(gray.at<uint8_t>(box.y + y, box.x + x));
  if (values.size() < 16) return std::nullopt;
  std::nth_element(values.begin(), values.begin() + values.size() / 50, values.end());
  return values[values.size() / 50];
}

// The samples of an edge profile: `inward` steps of `step` px into the ink, the centre, `outward` steps onto the
// paper.
struct ProfileShape {
  int inward;
  int outward;
  double step;
  int size() const { return inward + outward + 1; }
};

// The profile across an edge at `centre` (image pixels), `unit` the image step of one ideal pixel outwards; false
// when it leaves the image.
bool sampleProfile(const cv::Mat& gray, const cv::Point2d& centre, const cv::Point2d& unit, const ProfileShape& shape,
                   std::vector<double>* profile) {
  bool inside = true;
  for (int k = 0; k < shape.size() && inside; ++k) {
    const cv::Point2d q = centre + unit * ((k - shape.inward) * shape.step);
    inside = q.x >= 0 && q.y >= 0 && q.x <= gray.cols - 1 && q.y <= gray.rows - 1;
    if (inside) (*profile)[k] = bilinear(gray, q);
  }
  return inside;
}

// Where (ideal px from the profile's centre, outwards) the profile crosses halfway between ink and paper; none when
// it crosses more than once (noise or a second edge in the profile: unreliable here) or never.
std::optional<double> halfwayCrossing(const std::vector<double>& profile, const ProfileShape& shape, double tag_ink) {
  const int n = shape.size(), inward = shape.inward;
  const double ink = std::min(tag_ink, *std::min_element(profile.begin(), profile.begin() + inward + 1));
  const double paper = *std::max_element(profile.begin() + inward, profile.end());
  const double mid = 0.5 * (ink + paper);
  int crossings = 0;
  double where = 0.0;
  for (int k = 0; k + 1 < n; ++k) {
    if ((profile[k] - mid) * (profile[k + 1] - mid) <= 0.0 && profile[k + 1] != profile[k]) {
      ++crossings;
      where = (k + (mid - profile[k]) / (profile[k + 1] - profile[k]) - inward) * shape.step;
    }
  }
  if (crossings != 1) return std::nullopt;
  return where;
}

// The homogeneous line (ideal pixels) of the black square's edge from corner a to corner b, fitted to where its
// profiles cross halfway; none when the edge is too short or gives too few points.
std::optional<Eigen::Vector3d> edgeLine(const cv::Mat& gray, const IdealPixels& pixels, const cv::Point2d& a,
                                        const cv::Point2d& b, const cv::Point2d& centre, const ProfileShape& shape,
                                        double tag_ink) {
  const double length = cv::norm(b - a);
  if (length < 6.0) return std::nullopt;
  const cv::Point2d along = (b - a) / length;
  cv::Point2d normal(-along.y, along.x);
  if (normal.dot((a + b) * 0.5 - centre) < 0) normal = -normal;  // outwards, from ink to paper
  // Stay clear of the corners, where the neighbouring edges' blur bends the profile.
  const int count = std::max(4, static_cast<int>(length * 0.7));
  std::vector<cv::Point2d> centres, ends;
  for (int i = 0; i < count; ++i) {
    const cv::Point2d p = a + along * (length * (0.15 + 0.7 * (i + 0.5) / count));
    centres.push_back(p);
    ends.push_back(p + normal);
  }
  // Across a profile (a few pixels) the distortion is affine to far below 0.01 px: map the profile's centre
  // and its unit step into the image once, instead of every sample.
  const std::vector<cv::Point2d> image_centres = pixels.distort(centres), image_ends = pixels.distort(ends);
  std::vector<cv::Point2d> edge;
  std::vector<double> profile(shape.size());
  for (int i = 0; i < count; ++i) {
    const bool inside = sampleProfile(gray, image_centres[i], image_ends[i] - image_centres[i], shape, &profile);
    if (!inside || profile[shape.size() - 1] - profile[0] < 10.0) continue;  // cut off, occluded or no contrast here
    const std::optional<double> where = halfwayCrossing(profile, shape, tag_ink);
    if (!where) continue;
    edge.push_back(centres[i] + normal * *where);
  }
  if (edge.size() < 4) return std::nullopt;
  cv::Vec4d line;  // (vx, vy, x0, y0)
  cv::fitLine(edge, line, cv::DIST_L2, 0, 1e-6, 1e-6);
  // Homogeneous line through (x0, y0) with direction (vx, vy).
  return Eigen::Vector3d(line[0], line[1], 0.0).cross(Eigen::Vector3d(line[2], line[3], 1.0));
}

// Sub-pixel refinement of one tag's black-square corners (OpenCV pixel convention, libapriltag order).
// libapriltag's own edge refinement leaves corners 0.1-0.3 px off on small, blurred tags (measured on rendered
// images), which biases the pose. Here each edge of the black square is located along its normal, at many
// points, where the intensity crosses halfway between ink and paper, in undistorted ("ideal") pixel coordinates
// where the edges are straight; lines fitted to the four edges intersect in the refined corners. The profile
// reaches half a cell inwards (the middle of the black border ring, so the tag's inner bits stay out of it)
// and one cell outwards (the white border ring), and at most `reach` px either way. The ink level is the tag's
// darkest pixels, not the ring's: blur lightens a thin ring, and a light ink level would move every edge.
// Returns false (corners unchanged) when an edge gives too few points or a corner moves implausibly far.
bool refineTagCorners(const cv::Mat& gray, const PinholeCamera& camera, double cell, double reach,
                      cv::Point2d corners[4]) {
  const IdealPixels pixels(camera);
  const std::vector<cv::Point2d> ideal = pixels.undistort(std::vector<cv::Point2d>(corners, corners + 4));
  const cv::Point2d centre = (ideal[0] + ideal[1] + ideal[2] + ideal[3]) * 0.25;
  const std::optional<double> tag_ink = tagInkLevel(gray, corners);
  if (!tag_ink) return false;
  const double step = 0.25;
  const int inward = static_cast<int>(std::floor(std::min(reach, 0.5 * cell) / step));
  const int outward = static_cast<int>(std::floor(std::min(reach, 1.0 * cell) / step));
  if (inward < 3 || outward < 3) return false;
  const ProfileShape shape{inward, outward, step};
  Eigen::Vector3d lines[4];
  for (int e = 0; e < 4; ++e) {
    const std::optional<Eigen::Vector3d> line =
        edgeLine(gray, pixels, ideal[e], ideal[(e + 1) % 4], centre, shape, *tag_ink);
    if (!line) return false;
    lines[e] = *line;
  }
  // Corner k lies on edges k-1 (from corner k-1 to k) and k (from k to k+1).
  std::vector<cv::Point2d> refined;
  for (int k = 0; k < 4; ++k) {
    const Eigen::Vector3d x = lines[(k + 3) % 4].cross(lines[k]);
    if (std::abs(x.z()) < 1e-12) return false;
    refined.emplace_back(x.x() / x.z(), x.y() / x.z());
    if (cv::norm(refined.back() - ideal[k]) > reach) return false;  // refinement jumped: keep libapriltag's
  }
  const std::vector<cv::Point2d> image_refined = pixels.distort(refined);
  for (int k = 0; k < 4; ++k) corners[k] = image_refined[k];
  return true;
}

// ---- where to search ----

// A region of the image and the factor it is reduced by for the search (chessboard: scaled down; apriltag_grid:
// libapriltag's quad_decimate). The corners are always refined in the full-resolution image.
struct SearchArea {
  cv::Rect roi;
  double reduction = 1.0;
};

// The region of a tracked board: its box grown by `quiet` px (the margin a finder needs around the pattern) and
// by a quarter of its size (the board's motion until the next image), within the image, its top left corner at a
// multiple of `align` px.
cv::Rect trackedRegion(const TargetTrack& track, double quiet, const cv::Size& size, int align) {
  const double grow = quiet + 0.25 * std::max(track.box.width, track.box.height);
  const auto down = [align](double v) { return std::max(0, static_cast<int>(std::floor(v / align)) * align); };
  const cv::Point tl(down(track.box.x - grow), down(track.box.y - grow));
  const cv::Point br(static_cast<int>(std::ceil(track.box.br().x + grow)),
                     static_cast<int>(std::ceil(track.box.br().y + grow)));
  return cv::Rect(tl, br) & cv::Rect(cv::Point(0, 0), size);
}

// Shortest and longest distance between neighbouring points of a cols x rows grid stored row by row.
std::pair<double, double> gridSpacing(const std::vector<cv::Point2d>& p, int cols, int rows) {
  double shortest = 1e9, longest = 0.0;
  for (int r = 0; r < rows; ++r) {
    for (int c = 0; c < cols; ++c) {
      for (const auto& [dc, dr] : {std::pair<int, int>{1, 0}, std::pair<int, int>{0, 1}}) {
        if (c + dc >= cols || r + dr >= rows) continue;
        const double d = cv::norm(p[(r + dr) * cols + c + dc] - p[r * cols + c]);
        shortest = std::min(shortest, d);
        longest = std::max(longest, d);
      }
    }
  }
  return {shortest, longest};
}

// cornerSubPix's half window for an image `width` px wide: subpix_window_px at 640 px, scaled with the width, since
// the same optics blur a corner over proportionally more pixels of a finer sensor. A window of 5 px on the 3 px
// blur of a 1920 px wide image leaves the corners 0.15-0.3 px off and dependent on where the refinement starts;
// 15 px, 0.03-0.06 px (measured on the detection benchmark's rendered views).
int subpixWindow(const DetectorOptions& options, int width) {
  return std::max(2, static_cast<int>(options.subpix_window_px * std::max(1.0, width / 640.0)));
}

// ---- chessboard ----

// The whole image, scaled down to chessboard_search_width_px when it is wider (the search's cost grows with the
// pixel count).
SearchArea chessboardWholeImage(const cv::Mat& gray, const DetectorOptions& options) {
  SearchArea a;
  a.roi = cv::Rect(0, 0, gray.cols, gray.rows);
  if (options.chessboard_search_width_px > 0 && gray.cols > options.chessboard_search_width_px) {
    a.reduction = static_cast<double>(gray.cols) / options.chessboard_search_width_px;
  }
  return a;
}

// The board's region in the previous image, with two squares of quiet zone, at the whole search's scale (so that
// the finders see the board as they would in the whole image).
SearchArea chessboardTrackedArea(const TargetTrack& track, const cv::Mat& gray, const DetectorOptions& options) {
  SearchArea a = chessboardWholeImage(gray, options);
  a.roi = trackedRegion(track, 2.0 * track.spacing_px, gray.size(), 1);
  return a;
}

// OpenCV's finders on the search image. The quick one first: findChessboardCorners with its histogram and mean
// thresholds and CALIB_CB_FAST_CHECK, without the adaptive threshold, whose many trials on a noisy background cost
// up to seconds (measured: 2-8 ms per 640 x 480 image, and as accurate after cornerSubPix). Then, when it finds
// nothing, the finder chosen by chessboard_sb (findChessboardCornersSB is the more robust one).
bool runChessboardFinders(const cv::Mat& search, const cv::Size& pattern, const DetectorOptions& options,
                          std::vector<cv::Point2f>& found) {
  if (options.chessboard_quick &&
      cv::findChessboardCorners(search, pattern, found, cv::CALIB_CB_NORMALIZE_IMAGE | cv::CALIB_CB_FAST_CHECK)) {
    return true;
  }
  found.clear();
  if (options.chessboard_sb) {
    int flags = cv::CALIB_CB_NORMALIZE_IMAGE;
    if (options.chessboard_sb_accuracy) flags |= cv::CALIB_CB_ACCURACY;
    return cv::findChessboardCornersSB(search, pattern, found, flags);
  }
  int flags = cv::CALIB_CB_ADAPTIVE_THRESH | cv::CALIB_CB_NORMALIZE_IMAGE;
  if (options.chessboard_fast_check) flags |= cv::CALIB_CB_FAST_CHECK;
  return cv::findChessboardCorners(search, pattern, found, flags);
}

// Searches the board in `area`; the corners are returned in full-resolution pixels of the whole image.
bool searchChessboard(const cv::Mat& gray, const Target& target, const DetectorOptions& options, const SearchArea& area,
                      std::vector<cv::Point2f>& found, std::string& error) {
  cv::Mat search = gray(area.roi);
  if (area.reduction > 1.0)
    cv::resize(search, search, cv::Size(), 1.0 / area.reduction, 1.0 / area.reduction, cv::INTER_AREA);
  bool ok = false;
  try {
    ok = runChessboardFinders(search, cv::Size(target.cols, target.rows), options, found);
  } catch (const cv::Exception& e) {  // OpenCV refusing odd input must not take a node down
    error = std::string("chessboard search failed: ") + e.what();
    return false;
  }
  // Pixel centres at integers in both images: x_full = (x_small + 0.5) reduction - 0.5 + the region's corner.
  const auto scale = static_cast<float>(area.reduction);
  const cv::Point2f shift = cv::Point2f(0.5f, 0.5f) * scale - cv::Point2f(0.5f, 0.5f) + cv::Point2f(area.roi.tl());
  for (auto& p : found) p = p * scale + shift;
  return ok && static_cast<int>(found.size()) == target.pointCount();
}

// cornerSubPix with a window that stays inside one square (a larger one pulls corners onto neighbouring ones).
void refineChessboardCorners(const cv::Mat& gray, const Target& target, const DetectorOptions& options,
                             std::vector<cv::Point2f>& found) {
  if (options.subpix_window_px <= 0) return;
  const std::vector<cv::Point2d> points(found.begin(), found.end());
  const double spacing = gridSpacing(points, target.cols, target.rows).first;
  const int w = std::max(2, std::min(subpixWindow(options, gray.cols), static_cast<int>(0.4 * spacing)));
  cv::cornerSubPix(gray, found, cv::Size(w, w), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
}

// The board in the tracked region first (when `track` is given), else in the whole image.
bool findChessboard(const cv::Mat& gray, const Target& target, const DetectorOptions& options, const TargetTrack* track,
                    Detection& d) {
  std::vector<cv::Point2f> found;
  std::string error;
  bool ok = false;
  if (track) {
    ok = searchChessboard(gray, target, options, chessboardTrackedArea(*track, gray, options), found, error);
    d.tracked = ok;
  }
  if (!ok) {
    found.clear();
    error.clear();
    ok = searchChessboard(gray, target, options, chessboardWholeImage(gray, options), found, error);
  }
  if (!ok) {
    d.status = DetectionStatus::NoTarget;
    d.reason = !error.empty()
                   ? error
                   : "no " + std::to_string(target.cols) + " x " + std::to_string(target.rows) + " chessboard found";
    return false;
  }
  refineChessboardCorners(gray, target, options, found);
  const std::vector<cv::Point2f> ordered = orderChessboard(found, target, gray);
  for (int r = 0; r < target.rows; ++r) {
    for (int c = 0; c < target.cols; ++c) {
      const Eigen::Vector3d X = chessboardCorner(target, c, r);
      d.image_points.emplace_back(ordered[r * target.cols + c]);
      d.target_points.emplace_back(X.x(), X.y(), X.z());
      d.point_ids.push_back(r * target.cols + c);
    }
  }
  if (isSymmetric(target)) d.target_T_turned = targetTurn(target);
  return true;
}

// ---- apriltag_grid ----

// The board's tags libapriltag decodes, by tag index; tags of other ids and ids seen twice are left out and
// named in `note`.
std::map<int, const apriltag_detection_t*> boardTags(zarray_t* found, const Target& target,
                                                     const DetectorOptions& options, std::string& note) {
  std::map<int, std::vector<const apriltag_detection_t*>> by_index;
  int foreign = 0;
  for (int i = 0; i < zarray_size(found); ++i) {
    apriltag_detection_t* det;
    zarray_get(found, i, &det);
    if (det->hamming > options.max_hamming) continue;
    const int index = target.tagIndex(det->id);
    if (index < 0) {
      ++foreign;
      continue;
    }
    by_index[index].push_back(det);
  }
  std::map<int, const apriltag_detection_t*> tags;
  std::string duplicates;
  for (const auto& [index, dets] : by_index) {
    // A tag id seen twice means two boards (or a false decode): neither copy can be trusted.
    if (dets.size() > 1) {
      duplicates += (duplicates.empty() ? "" : ", ") + std::to_string(target.first_id + index);
      continue;
    }
    tags[index] = dets[0];
  }
  if (!duplicates.empty()) note += "; ignored tag ids seen twice: " + duplicates;
  if (foreign > 0) note += "; " + std::to_string(foreign) + " tags not on this board";
  return tags;
}

// Decimation of the search when quad_decimate is 0: one step per 640 px of width (1920 x 1080: 3), which keeps the
// cells of the detection benchmark's smallest tags (0.3 m away) at 3 px or more; libapriltag finds every tag of its
// views with cells of 1.5 px or more after decimation and misses some below (measured). The corners are refined at
// full resolution whatever the decimation.
constexpr int kTagSearchWidthPx = 640;

SearchArea tagWholeImage(const cv::Mat& gray, const DetectorOptions& options) {
  SearchArea a;
  a.roi = cv::Rect(0, 0, gray.cols, gray.rows);
  a.reduction = options.quad_decimate >= 1.0 ? options.quad_decimate : std::max(1, gray.cols / kTagSearchWidthPx);
  return a;
}

// The board's region in the previous image with one tag side of quiet zone (each tag's white border), at the whole
// search's decimation, its corner on the grid of libapriltag's decimation and 4 x 4 threshold tiles (12 px per
// decimation step covers 1.5 too): the region's decimated pixels and tiles are the whole image's, so the tags found
// in it are those the whole search finds, with the same corners (tiles differ only along the region's border).
SearchArea tagTrackedArea(const TargetTrack& track, const cv::Mat& gray, const DetectorOptions& options) {
  SearchArea a = tagWholeImage(gray, options);
  a.roi = trackedRegion(track, track.spacing_px, gray.size(), 12 * static_cast<int>(std::ceil(a.reduction)));
  return a;
}

// The board's tags libapriltag finds in `area` (decimated by its reduction), their corners refined at full
// resolution, added to `d`; tags of other boards and ids seen twice are named in `note`.
// libapriltag crashes on images under 3 rows after decimation (measured); none that small holds a tag.
bool tooSmallForTags(const SearchArea& area) {
  return std::min(area.roi.width, area.roi.height) < std::max(16, static_cast<int>(std::ceil(4 * area.reduction)));
}

void searchTags(const cv::Mat& gray, const PinholeCamera& camera, const Target& target, const DetectorOptions& options,
                apriltag_detector_t* detector, int width_at_border, const SearchArea& area, Detection& d,
                std::string& note) {
  if (tooSmallForTags(area)) return;
  const cv::Mat region = gray(area.roi);  // no copy: libapriltag reads the region through the image's stride
  image_u8_t im{region.cols, region.rows, static_cast<int32_t>(region.step[0]),
                const_cast<uint8_t*>(region.ptr<uint8_t>())};
  detector->quad_decimate = static_cast<float>(area.reduction);
  zarray_t* found = apriltag_detector_detect(detector, &im);
  for (const auto& [index, det] : boardTags(found, target, options, note)) {
    const int c = index % target.cols, r = index / target.cols;
    // libapriltag puts pixel centres at half-integers (the image's corner is 0, 0); OpenCV, and the camera
    // calibration, at integers. Measured on rendered images: the raw corners sit +0.5 px off.
    cv::Point2d corners[4];
    for (int k = 0; k < 4; ++k) {
      corners[k] = cv::Point2d(det->p[k][0] - 0.5 + area.roi.x, det->p[k][1] - 0.5 + area.roi.y);
    }
    if (options.tag_edge_refine) {
      // One cell of the tag in pixels, from the black square's shortest side.
      double side = 1e9;
      for (int k = 0; k < 4; ++k) side = std::min(side, cv::norm(corners[(k + 1) % 4] - corners[k]));
      refineTagCorners(gray, camera, side / width_at_border, options.tag_edge_reach_px, corners);
    }
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d X = tagCorner(target, c, r, k);
      d.image_points.push_back(corners[k]);
      d.target_points.emplace_back(X.x(), X.y(), X.z());
      d.point_ids.push_back(4 * index + k);
    }
    ++d.tags;
  }
  apriltag_detections_destroy(found);
}

// The tags in the tracked region first (when `track` is given; kept when it holds as many of the board's tags as
// the previous image did), else in the whole image.
bool findTags(const cv::Mat& gray, const PinholeCamera& camera, const Target& target, const DetectorOptions& options,
              apriltag_detector_t* detector, int width_at_border, const TargetTrack* track, Detection& d) {
  const SearchArea whole = tagWholeImage(gray, options);
  if (tooSmallForTags(whole)) {
    d.status = DetectionStatus::NoTarget;
    d.reason =
        "image of " + std::to_string(gray.cols) + " x " + std::to_string(gray.rows) + " px is too small for a tag";
    return false;
  }
  std::string note;
  if (track) {
    searchTags(gray, camera, target, options, detector, width_at_border, tagTrackedArea(*track, gray, options), d,
               note);
    d.tracked = d.tags > 0 && d.tags >= track->tags;
  }
  if (!d.tracked) {
    d = Detection();
    note.clear();
    searchTags(gray, camera, target, options, detector, width_at_border, whole, d, note);
  }
  if (d.tags == 0) {
    d.status = DetectionStatus::NoTarget;
    d.reason = "no tag of the board (" + target.family + " ids " + std::to_string(target.first_id) + ".." +
               std::to_string(target.first_id + target.cols * target.rows - 1) + ") found" + note;
    return false;
  }
  if (d.tags < options.min_tags) {
    d.status = DetectionStatus::TooFewCorners;
    d.corners = static_cast<int>(d.image_points.size());
    d.reason = std::to_string(d.tags) + " of the board's " + std::to_string(target.cols * target.rows) +
               " tags seen (" + std::to_string(d.corners) + " corners), min_tags is " +
               std::to_string(options.min_tags) + note;
    return false;
  }
  return true;
}

// ---- charuco ----

// The board's markers OpenCV decodes: their corners by marker index (ids of other boards and ids seen twice left
// out).
std::map<int, std::vector<cv::Point2f>> boardMarkers(const cv::Mat& gray, const Target& target,
                                                     const cv::Ptr<cv::aruco::Dictionary>& dictionary,
                                                     const cv::Ptr<cv::aruco::DetectorParameters>& parameters) {
  std::vector<std::vector<cv::Point2f>> corners;
  std::vector<int> ids;
  cv::aruco::detectMarkers(gray, dictionary, corners, ids, parameters);
  std::map<int, std::vector<cv::Point2f>> markers;
  std::map<int, int> seen;
  for (size_t i = 0; i < ids.size(); ++i) {
    const int index = ids[i] - target.first_id;
    if (index < 0 || index >= target.markerCount()) continue;
    if (++seen[index] > 1) continue;
    markers[index] = corners[i];
  }
  for (const auto& [index, count] : seen)
    if (count > 1) markers.erase(index);
  return markers;
}

// Inner corner (c, r)'s pixel refined from its prediction through the board pose `camera_T_target`; false when it is
// out of the image or the refinement leaves its window (drawn onto something else). The window stays inside the
// white margin between the corner and its markers' nearest corners (their edges would pull cornerSubPix off the
// saddle), and within 40 % of a square.
bool refineCharucoCorner(const cv::Mat& gray, const PinholeCamera& camera, const Target& target,
                         const DetectorOptions& options, const Eigen::Isometry3d& camera_T_target, int c, int r,
                         cv::Point2f* pixel) {
  const double s = target.square_size, m = 0.5 * (target.square_size - target.marker_size);
  const Eigen::Vector3d X = charucoCorner(target, c, r);
  const std::vector<cv::Point3d> around = {
      {X.x(), X.y(), 0},         {X.x() + s, X.y(), 0},     {X.x(), X.y() + s, 0},
      {X.x() - s, X.y(), 0},     {X.x(), X.y() - s, 0},     {X.x() + m, X.y() + m, 0},
      {X.x() - m, X.y() - m, 0}, {X.x() + m, X.y() - m, 0}, {X.x() - m, X.y() + m, 0}};
  const std::vector<cv::Point2d> p = projectTargetPoints(around, camera_T_target, camera);
  // The square window of half-size w lies within w sqrt(2) of the corner, whatever the board's roll.
  double spacing = 1e9, margin = 1e9;
  for (int k = 1; k < 5; ++k) spacing = std::min(spacing, cv::norm(p[k] - p[0]));
  for (int k = 5; k < 9; ++k) margin = std::min(margin, cv::norm(p[k] - p[0]) / std::sqrt(2.0));
  const int w = std::max(
      2, std::min({subpixWindow(options, gray.cols), static_cast<int>(0.4 * spacing), static_cast<int>(margin)}));
  if (p[0].x < w + 1 || p[0].y < w + 1 || p[0].x > gray.cols - w - 2 || p[0].y > gray.rows - w - 2) return false;
  std::vector<cv::Point2f> corner = {cv::Point2f(static_cast<float>(p[0].x), static_cast<float>(p[0].y))};
  cv::cornerSubPix(gray, corner, cv::Size(w, w), cv::Size(-1, -1),
                   cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-4));
  if (cv::norm(cv::Point2d(corner[0]) - p[0]) > w) return false;
  *pixel = corner[0];
  return true;
}

// Every inner corner with charuco_min_markers of its two neighbouring markers (in the white squares touching it
// diagonally) seen, refined from the board pose camera_T_target.
Detection charucoCorners(const cv::Mat& gray, const PinholeCamera& camera, const Target& target,
                         const DetectorOptions& options, const std::map<int, std::vector<cv::Point2f>>& markers,
                         const Eigen::Isometry3d& camera_T_target) {
  Detection d;
  for (int r = 0; r + 1 < target.rows; ++r) {
    for (int c = 0; c + 1 < target.cols; ++c) {
      int neighbours = 0;
      for (int k = 0; k < target.markerCount(); ++k) {
        int x, y;
        target.markerSquare(k, &x, &y);
        if ((x == c || x == c + 1) && (y == r || y == r + 1) && markers.count(k)) ++neighbours;
      }
      cv::Point2f pixel;
      if (neighbours < options.charuco_min_markers ||
          !refineCharucoCorner(gray, camera, target, options, camera_T_target, c, r, &pixel)) {
        continue;
      }
      const Eigen::Vector3d X = charucoCorner(target, c, r);
      d.image_points.emplace_back(pixel);
      d.target_points.emplace_back(X.x(), X.y(), X.z());
      d.point_ids.push_back(r * (target.cols - 1) + c);
    }
  }
  return d;
}

// The board pose from 2D-3D points without the quality checks (a first guess for the corners).
std::optional<Eigen::Isometry3d> roughPose(Detection points, const PinholeCamera& camera,
                                           const DetectorOptions& options) {
  DetectorOptions lenient = options;
  lenient.max_rms_px = 1e9;
  lenient.max_obliquity_deg = 90.0;
  estimatePose(points, camera, lenient);
  if (!points.has_pose) return std::nullopt;
  return points.camera_T_target;
}

// The inner corners between the markers seen. OpenCV 4.6's interpolateCornersCharuco is not used: it misplaces
// corners (opencv_contrib#3301 and #3367) and returns them half a pixel off the pixel-centre convention of
// cornerSubPix and the camera calibration (measured). Instead the board's pose from the marker corners predicts
// each inner corner through the camera model and cornerSubPix refines it; the pose of those corners then predicts
// them again (the markers' own corners are less accurate) for a second refinement.
bool findCharuco(const cv::Mat& gray, const PinholeCamera& camera, const Target& target, const DetectorOptions& options,
                 const cv::Ptr<cv::aruco::Dictionary>& dictionary,
                 const cv::Ptr<cv::aruco::DetectorParameters>& parameters, Detection& d) {
  std::map<int, std::vector<cv::Point2f>> markers;
  try {
    markers = boardMarkers(gray, target, dictionary, parameters);
  } catch (const cv::Exception& e) {
    d.status = DetectionStatus::NoTarget;
    d.reason = std::string("marker search failed: ") + e.what();
    return false;
  }
  d.tags = static_cast<int>(markers.size());
  if (markers.empty()) {
    d.status = DetectionStatus::NoTarget;
    d.reason = "no marker of the board (" + target.dictionary + " ids " + std::to_string(target.first_id) + ".." +
               std::to_string(target.first_id + target.markerCount() - 1) + ") found";
    return false;
  }
  Detection marker_points;
  for (const auto& [index, corners] : markers) {
    for (int k = 0; k < 4; ++k) {
      const Eigen::Vector3d X = charucoMarkerCorner(target, index, k);
      marker_points.image_points.emplace_back(corners[k]);
      marker_points.target_points.emplace_back(X.x(), X.y(), X.z());
    }
  }
  const std::optional<Eigen::Isometry3d> guess = roughPose(marker_points, camera, options);
  if (!guess) {
    d.status = DetectionStatus::PnpFailed;
    d.reason = "no pose for the " + std::to_string(markers.size()) + " markers seen";
    return false;
  }
  Detection corners = charucoCorners(gray, camera, target, options, markers, *guess);
  if (corners.image_points.size() >= 4) {
    if (const auto better = roughPose(corners, camera, options)) {
      Detection again = charucoCorners(gray, camera, target, options, markers, *better);
      if (again.image_points.size() >= corners.image_points.size()) corners = std::move(again);
    }
  }
  if (corners.image_points.empty()) {
    d.status = DetectionStatus::TooFewCorners;
    d.reason = std::to_string(markers.size()) + " markers seen but no inner corner between " +
               std::to_string(options.charuco_min_markers) + " of them";
    return false;
  }
  d.image_points = std::move(corners.image_points);
  d.target_points = std::move(corners.target_points);
  d.point_ids = std::move(corners.point_ids);
  return true;
}

// Covariance of the pose image_T_target = (rvec, tvec) in the convention of Detection::covariance (detector.h)
// from the corners' Jacobian: the pixels depend on the camera-frame point p = R X + t, so the Jacobian of the
// pixels with respect to tvec is the one with respect to p, and the error [w; v] right-multiplied onto the pose
// moves p by R (w x X + v), i.e. dp/dw = -R [X]x and dp/dv = R. The covariance is the same for camera_T_target,
// which differs from image_T_target by a rotation on the left.
std::optional<Matrix6d> poseCovariance(const std::vector<cv::Point3d>& target_points, const cv::Mat& rvec,
                                       const cv::Mat& tvec, const cv::Mat& K, const cv::Mat& D, double sigma2) {
  std::vector<cv::Point2d> projected;
  cv::Mat jacobian;
  cv::projectPoints(target_points, rvec, tvec, K, D, projected, jacobian);
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Matrix3d R;
  cv::cv2eigen(Rcv, R);
  Matrix6d information = Matrix6d::Zero();
  for (size_t i = 0; i < target_points.size(); ++i) {
    Eigen::Matrix<double, 2, 3> dpixel_dp;
    for (int row = 0; row < 2; ++row)
      for (int col = 0; col < 3; ++col) dpixel_dp(row, col) = jacobian.at<double>(2 * i + row, 3 + col);
    const Eigen::Vector3d X(target_points[i].x, target_points[i].y, target_points[i].z);
    Eigen::Matrix<double, 2, 6> J;
    J.leftCols<3>() = -dpixel_dp * R * skew(X);
    J.rightCols<3>() = dpixel_dp * R;
    information += J.transpose() * J;
  }
  const Eigen::SelfAdjointEigenSolver<Matrix6d> eig(information);
  if (eig.info() != Eigen::Success || !(eig.eigenvalues()(0) > 1e-12 * eig.eigenvalues()(5))) return std::nullopt;
  Matrix6d covariance =
      sigma2 * eig.eigenvectors() * eig.eigenvalues().cwiseInverse().asDiagonal() * eig.eigenvectors().transpose();
  covariance = 0.5 * (covariance + covariance.transpose());
  if (!isCovariance(covariance)) return std::nullopt;
  return covariance;
}

// Where `d` found the board, for the next image's search (an invalid track when it found no board).
TargetTrack trackOf(const Detection& d, const Target& target) {
  TargetTrack t;
  if (d.image_points.empty() || target.type == TargetType::Charuco) return t;
  std::vector<cv::Point2f> points(d.image_points.begin(), d.image_points.end());
  t.box = cv::boundingRect(points);
  if (target.type == TargetType::Chessboard) {
    t.spacing_px = gridSpacing(d.image_points, target.cols, target.rows).second;
  } else {
    for (size_t i = 0; i + 3 < d.image_points.size(); i += 4) {
      for (int k = 0; k < 4; ++k) {
        t.spacing_px = std::max(t.spacing_px, cv::norm(d.image_points[i + (k + 1) % 4] - d.image_points[i + k]));
      }
    }
    t.tags = d.tags;
  }
  t.valid = t.spacing_px > 0.0 && t.box.area() > 0.0;
  return t;
}

}  // namespace

std::string toString(DetectionStatus s) {
  switch (s) {
    case DetectionStatus::Ok:
      return "ok";
    case DetectionStatus::NoTarget:
      return "no_target";
    case DetectionStatus::TooFewCorners:
      return "too_few_corners";
    case DetectionStatus::PnpFailed:
      return "pnp_failed";
    case DetectionStatus::RmsTooHigh:
      return "rms_too_high";
    case DetectionStatus::TooOblique:
      return "too_oblique";
  }
  return "unknown";
}

namespace {

// Upper bounds: beyond them a setting no longer describes an image (or asks for absurd resources).
double atMost(double v, double max, const std::string& where) {
  if (v > max) throw HandEyeError(where + ": must be at most " + std::to_string(static_cast<long>(max)));
  return v;
}

void parseChessboardOptions(const YAML::Node& node, const std::string& source, DetectorOptions& o) {
  const auto where = [&](const char* k) { return source + ": detection." + k; };
  if (node["chessboard_sb"]) o.chessboard_sb = boolean(node["chessboard_sb"], where("chessboard_sb"));
  if (node["chessboard_sb_accuracy"]) {
    o.chessboard_sb_accuracy = boolean(node["chessboard_sb_accuracy"], where("chessboard_sb_accuracy"));
  }
  if (node["chessboard_fast_check"]) {
    o.chessboard_fast_check = boolean(node["chessboard_fast_check"], where("chessboard_fast_check"));
  }
  if (node["chessboard_quick"]) o.chessboard_quick = boolean(node["chessboard_quick"], where("chessboard_quick"));
  if (node["subpix_window_px"]) {
    o.subpix_window_px = integer(node["subpix_window_px"], where("subpix_window_px"));
    if (o.subpix_window_px < 0) throw HandEyeError(where("subpix_window_px") + ": must not be negative");
    atMost(o.subpix_window_px, 100, where("subpix_window_px"));
  }
  if (node["chessboard_search_width_px"]) {
    o.chessboard_search_width_px = integer(node["chessboard_search_width_px"], where("chessboard_search_width_px"));
    if (o.chessboard_search_width_px < 0) {
      throw HandEyeError(where("chessboard_search_width_px") + ": must not be negative");
    }
    atMost(o.chessboard_search_width_px, 100000, where("chessboard_search_width_px"));
  }
}

void parseAprilTagOptions(const YAML::Node& node, const std::string& source, DetectorOptions& o) {
  const auto where = [&](const char* k) { return source + ": detection." + k; };
  if (node["min_tags"]) {
    o.min_tags = integer(node["min_tags"], where("min_tags"));
    if (o.min_tags < 1) throw HandEyeError(where("min_tags") + ": must be at least 1");
    atMost(o.min_tags, 1000000, where("min_tags"));
  }
  if (node["max_hamming"]) {
    o.max_hamming = integer(node["max_hamming"], where("max_hamming"));
    if (o.max_hamming < 0 || o.max_hamming > 2) throw HandEyeError(where("max_hamming") + ": must be 0, 1 or 2");
  }
  if (node["quad_decimate"]) {
    o.quad_decimate = number(node["quad_decimate"], where("quad_decimate"));
    if (o.quad_decimate != 0.0 && o.quad_decimate < 1.0) {
      throw HandEyeError(where("quad_decimate") + ": must be 0 (automatic) or at least 1");
    }
    atMost(o.quad_decimate, 100, where("quad_decimate"));
  }
  if (node["quad_sigma"]) {
    o.quad_sigma = atMost(nonNegativeNumber(node["quad_sigma"], where("quad_sigma")), 100, where("quad_sigma"));
  }
  if (node["refine_edges"]) o.refine_edges = boolean(node["refine_edges"], where("refine_edges"));
  if (node["decode_sharpening"]) {
    o.decode_sharpening = atMost(nonNegativeNumber(node["decode_sharpening"], where("decode_sharpening")), 100,
                                 where("decode_sharpening"));
  }
  if (node["threads"]) {
    o.threads = integer(node["threads"], where("threads"));
    if (o.threads < 1) throw HandEyeError(where("threads") + ": must be at least 1");
    atMost(o.threads, 64, where("threads"));
  }
  if (node["tag_edge_refine"]) o.tag_edge_refine = boolean(node["tag_edge_refine"], where("tag_edge_refine"));
  if (node["tag_edge_reach_px"]) {
    o.tag_edge_reach_px =
        atMost(positiveNumber(node["tag_edge_reach_px"], where("tag_edge_reach_px")), 1000, where("tag_edge_reach_px"));
  }
}

}  // namespace

DetectorOptions parseDetectorOptions(const YAML::Node& node, const std::string& source, const DetectorOptions& base) {
  DetectorOptions o = base;
  if (!node || node.IsNull()) return o;
  if (!node.IsMap()) throw HandEyeError(source + ": detection: expected a mapping");
  checkKeys(node,
            {"max_rms_px", "max_obliquity_deg", "chessboard_sb", "chessboard_sb_accuracy", "chessboard_fast_check",
             "chessboard_quick", "subpix_window_px", "chessboard_search_width_px", "min_tags", "max_hamming",
             "quad_decimate", "quad_sigma", "refine_edges", "decode_sharpening", "threads", "tag_edge_refine",
             "tag_edge_reach_px", "charuco_min_markers", "track"},
            source, "detection.");
  const auto where = [&](const char* k) { return source + ": detection." + k; };
  if (node["max_rms_px"]) {
    o.max_rms_px = atMost(positiveNumber(node["max_rms_px"], where("max_rms_px")), 1e4, where("max_rms_px"));
  }
  if (node["max_obliquity_deg"]) {
    o.max_obliquity_deg = positiveNumber(node["max_obliquity_deg"], where("max_obliquity_deg"));
    if (o.max_obliquity_deg > 90.0) throw HandEyeError(where("max_obliquity_deg") + ": must be at most 90");
  }
  parseChessboardOptions(node, source, o);
  parseAprilTagOptions(node, source, o);
  if (node["charuco_min_markers"]) {
    o.charuco_min_markers = integer(node["charuco_min_markers"], where("charuco_min_markers"));
    if (o.charuco_min_markers < 1 || o.charuco_min_markers > 2) {
      throw HandEyeError(where("charuco_min_markers") + ": must be 1 or 2");
    }
  }
  if (node["track"]) o.track = boolean(node["track"], where("track"));
  return o;
}

DetectorOptions loadDetectorOptions(const std::string& path, const DetectorOptions& base) {
  const YAML::Node root = loadMapping(readTextFile(path, kMaxSettingsFileBytes), path);
  try {
    return parseDetectorOptions(root["detection"], path, base);
  } catch (const YAML::Exception& e) {
    throw HandEyeError(path + ": unexpected structure (" + e.what() + ")");
  }
}

// libapriltag's detector and family, created once per TargetDetector.
struct TargetDetector::AprilTag {
  FamilyPtr family;
  apriltag_detector_t* detector = nullptr;
  ~AprilTag() {
    if (detector) apriltag_detector_destroy(detector);
  }
};

// OpenCV's ArUco dictionary and marker detector settings, created once per TargetDetector (charuco).
struct TargetDetector::Aruco {
  cv::Ptr<cv::aruco::Dictionary> dictionary;
  cv::Ptr<cv::aruco::DetectorParameters> parameters;
};

TargetDetector::TargetDetector(const Target& target, const DetectorOptions& options)
    : target_(target), options_(options) {
  if (target_.type == TargetType::Charuco) {
    aruco_ = std::make_unique<Aruco>();
    aruco_->dictionary = arucoDictionary(target_.dictionary);
    aruco_->parameters = cv::aruco::DetectorParameters::create();
    // Sub-pixel marker corners give better first guesses of the chessboard corners between them.
    aruco_->parameters->cornerRefinementMethod = cv::aruco::CORNER_REFINE_SUBPIX;
    return;
  }
  if (target_.type != TargetType::AprilTagGrid) return;
  if (options_.min_tags > target_.cols * target_.rows) {
    throw HandEyeError("detection.min_tags is " + std::to_string(options_.min_tags) + " but the board has only " +
                       std::to_string(target_.cols * target_.rows) + " tags");
  }
  apriltag_ = std::make_unique<AprilTag>();
  apriltag_->family = createFamily(target_.family);
  apriltag_->detector = apriltag_detector_create();
  apriltag_detector_add_family_bits(apriltag_->detector, apriltag_->family.get(), options_.max_hamming);
  apriltag_->detector->quad_decimate = 1.0f;  // set for each search (tagWholeImage, tagTrackedArea)
  apriltag_->detector->quad_sigma = static_cast<float>(options_.quad_sigma);
  apriltag_->detector->refine_edges = options_.refine_edges;
  apriltag_->detector->decode_sharpening = options_.decode_sharpening;
  apriltag_->detector->nthreads = options_.threads;
}

TargetDetector::~TargetDetector() = default;

Detection TargetDetector::detect(const cv::Mat& image, const PinholeCamera& camera) const {
  return search(image, camera, nullptr);
}

Detection TargetDetector::detect(const cv::Mat& image, const PinholeCamera& camera, TargetTrack& track) const {
  const bool use = options_.track && track.valid && target_.type != TargetType::Charuco;
  Detection d = search(image, camera, use ? &track : nullptr);
  track = trackOf(d, target_);
  return d;
}

Detection TargetDetector::search(const cv::Mat& image, const PinholeCamera& camera, const TargetTrack* track) const {
  const cv::Mat gray = toGray(image, camera);
  Detection d;
  bool found = false;
  switch (target_.type) {
    case TargetType::Chessboard:
      found = findChessboard(gray, target_, options_, track, d);
      break;
    case TargetType::AprilTagGrid:
      found =
          findTags(gray, camera, target_, options_, apriltag_->detector, apriltag_->family->width_at_border, track, d);
      break;
    case TargetType::Charuco:
      found = findCharuco(gray, camera, target_, options_, aruco_->dictionary, aruco_->parameters, d);
      break;
  }
  if (found) estimatePose(d, camera, options_);
  return d;
}

void estimatePose(Detection& d, const PinholeCamera& camera, const DetectorOptions& options) {
  d.corners = static_cast<int>(d.image_points.size());
  d.has_pose = false;
  d.covariance.reset();
  d.sigma_px = 0.0;
  if (d.corners < 4) {
    d.status = DetectionStatus::TooFewCorners;
    d.reason = std::to_string(d.corners) + " corners found, PnP needs at least 4";
    return;
  }
  const cv::Mat K(camera.K), D(camera.D, true);
  cv::Mat rvec, tvec;
  bool solved = false;
  try {
    // IPPE gives the planar pose in closed form (choosing the better of its two solutions); LM then
    // minimises the reprojection error through the full distortion model.
    solved = cv::solvePnP(d.target_points, d.image_points, K, D, rvec, tvec, false, cv::SOLVEPNP_IPPE);
    if (solved) {
      cv::solvePnPRefineLM(d.target_points, d.image_points, K, D, rvec, tvec,
                           cv::TermCriteria(cv::TermCriteria::EPS + cv::TermCriteria::COUNT, 50, 1e-12));
    }
  } catch (const cv::Exception& e) {
    solved = false;
  }
  if (!solved || cv::countNonZero(rvec != rvec) > 0 || cv::countNonZero(tvec != tvec) > 0) {
    d.status = DetectionStatus::PnpFailed;
    d.reason = "PnP found no pose for the " + std::to_string(d.corners) + " corners";
    return;
  }
  cv::Mat Rcv;
  cv::Rodrigues(rvec, Rcv);
  Eigen::Matrix3d R;
  Eigen::Vector3d t;
  cv::cv2eigen(Rcv, R);
  cv::cv2eigen(tvec, t);
  Eigen::Isometry3d image_T_target = Eigen::Isometry3d::Identity();
  image_T_target.linear() = R;
  image_T_target.translation() = t;
  d.camera_T_target = Eigen::Isometry3d(camera.camera_R_image) * image_T_target;
  d.has_pose = true;

  std::vector<cv::Point2d> projected;
  cv::projectPoints(d.target_points, rvec, tvec, K, D, projected);
  double sum = 0.0;
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (int i = 0; i < d.corners; ++i) {
    const cv::Point2d e = projected[i] - d.image_points[i];
    sum += e.dot(e);
    centroid += image_T_target * Eigen::Vector3d(d.target_points[i].x, d.target_points[i].y, d.target_points[i].z);
  }
  d.rms_px = std::sqrt(sum / d.corners);
  // The pixel noise from the residuals over their redundancy (2 per corner, 6 for the pose).
  const double sigma2 = sum / (2.0 * d.corners - 6.0);
  d.sigma_px = std::sqrt(sigma2);
  d.covariance = poseCovariance(d.target_points, rvec, tvec, K, D, sigma2);
  // The target's z axis points into the board, away from a camera facing its printed side.
  const double c = R.col(2).dot(centroid.normalized());
  d.obliquity_deg = std::acos(std::max(-1.0, std::min(1.0, c))) * kRadToDeg;

  if (d.rms_px > options.max_rms_px) {
    d.status = DetectionStatus::RmsTooHigh;
    d.reason = "reprojection RMS " + fixed(d.rms_px, 3) + " px exceeds max_rms_px " + fixed(options.max_rms_px, 3);
  } else if (d.obliquity_deg > options.max_obliquity_deg) {
    d.status = DetectionStatus::TooOblique;
    d.reason = "target seen " + fixed(d.obliquity_deg, 1) + " deg from face-on, more than max_obliquity_deg " +
               fixed(options.max_obliquity_deg, 1);
  } else {
    d.status = DetectionStatus::Ok;
    d.reason.clear();
  }
}

std::vector<cv::Point2d> projectTargetPoints(const std::vector<cv::Point3d>& target_points,
                                             const Eigen::Isometry3d& camera_T_target, const PinholeCamera& camera) {
  std::vector<cv::Point2d> projected;
  if (target_points.empty()) return projected;
  cv::Mat rvec, tvec;
  toRvecTvec(Eigen::Isometry3d(camera.camera_R_image.transpose()) * camera_T_target, rvec, tvec);
  cv::projectPoints(target_points, rvec, tvec, cv::Mat(camera.K), cv::Mat(camera.D, true), projected);
  return projected;
}

cv::Mat drawDetection(const cv::Mat& image, const Detection& d, const PinholeCamera& camera, const Target& target) {
  cv::Mat out;
  if (image.channels() == 1)
    cv::cvtColor(image, out, cv::COLOR_GRAY2BGR);
  else if (image.channels() == 4)
    cv::cvtColor(image, out, cv::COLOR_BGRA2BGR);
  else
    out = image.clone();
  const double scale = std::max(1.0, out.cols / 640.0);
  const int thick = std::max(1, static_cast<int>(std::lround(scale)));
  if (target.type == TargetType::Chessboard && d.corners == target.pointCount()) {
    std::vector<cv::Point2f> corners(d.image_points.begin(), d.image_points.end());
    cv::drawChessboardCorners(out, cv::Size(target.cols, target.rows), corners, true);
  } else if (target.type == TargetType::Charuco) {
    for (size_t i = 0; i < d.image_points.size(); ++i) {
      cv::circle(out, d.image_points[i], 4 * thick, cv::Scalar(0, 200, 255), thick, cv::LINE_AA);
      cv::putText(out, std::to_string(d.point_ids[i]), d.image_points[i] + cv::Point2d(5 * thick, -5 * thick),
                  cv::FONT_HERSHEY_SIMPLEX, 0.4 * scale, cv::Scalar(0, 200, 255), thick, cv::LINE_AA);
    }
  } else {
    for (size_t i = 0; i + 3 < d.image_points.size(); i += 4) {
      std::vector<cv::Point> quad;
      for (int k = 0; k < 4; ++k) quad.emplace_back(d.image_points[i + k]);
      cv::polylines(out, quad, true, cv::Scalar(0, 200, 255), thick, cv::LINE_AA);
      cv::circle(out, quad[3], 2 * thick, cv::Scalar(255, 0, 255), cv::FILLED, cv::LINE_AA);
      const int id = target.first_id + d.point_ids[i] / 4;
      cv::putText(out, std::to_string(id), (quad[0] + quad[2]) / 2, cv::FONT_HERSHEY_SIMPLEX, 0.4 * scale,
                  cv::Scalar(0, 200, 255), thick, cv::LINE_AA);
    }
  }
  if (d.has_pose) {
    const double len = target.type == TargetType::AprilTagGrid ? target.tag_size : 2.0 * target.square_size;
    const std::vector<cv::Point3d> axes = {{0, 0, 0}, {len, 0, 0}, {0, len, 0}, {0, 0, len}};
    const std::vector<cv::Point2d> p = projectTargetPoints(axes, d.camera_T_target, camera);
    const cv::Scalar colours[3] = {cv::Scalar(0, 0, 255), cv::Scalar(0, 255, 0), cv::Scalar(255, 0, 0)};
    for (int k = 0; k < 3; ++k) cv::line(out, p[0], p[k + 1], colours[k], 2 * thick, cv::LINE_AA);
  }
  std::string line;
  if (d.ok()) {
    line = "ok: rms " + fixed(d.rms_px, 2) + " px, " + std::to_string(d.corners) + " corners, z " +
           fixed(d.camera_T_target.translation().z(), 3) + " m";
  } else {
    line = toString(d.status) + ": " + d.reason;
  }
  cv::putText(out, line, cv::Point(static_cast<int>(8 * scale), static_cast<int>(20 * scale)), cv::FONT_HERSHEY_SIMPLEX,
              0.5 * scale, d.ok() ? cv::Scalar(0, 255, 0) : cv::Scalar(0, 0, 255), thick, cv::LINE_AA);
  return out;
}

}  // namespace handeye_ata
