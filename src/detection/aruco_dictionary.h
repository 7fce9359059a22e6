// Private: OpenCV's predefined ArUco dictionaries by name (ChArUco boards), and the cells of a marker.
#pragma once

#include <opencv2/aruco/dictionary.hpp>
#include <string>
#include <vector>

namespace handeye_ata {
namespace detail {

/// Names of OpenCV's predefined dictionaries (DICT_4X4_50 ... DICT_APRILTAG_36h11), in enum order.
const std::vector<std::string>& arucoDictionaryNames();

/// The named dictionary; throws HandEyeError naming the known ones for another name.
cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name);

/// Cells of marker `id` with its one-cell black border: (markerSize + 2)^2 cells, row-major, true = black.
struct MarkerBitmap {
  int size = 0;
  std::vector<bool> black;
};
MarkerBitmap markerBitmap(const cv::aruco::Dictionary& dictionary, int id);

}  // namespace detail
}  // namespace handeye_ata
