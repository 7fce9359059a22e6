#include "aruco_dictionary.h"

#include "handeye_ata/core/error.h"

namespace handeye_ata {
namespace detail {

const std::vector<std::string>& arucoDictionaryNames() {
  static const std::vector<std::string> names = {
      "DICT_4X4_50",        "DICT_4X4_100",        "DICT_4X4_250",       "DICT_4X4_1000",      "DICT_5X5_50",
      "DICT_5X5_100",       "DICT_5X5_250",        "DICT_5X5_1000",      "DICT_6X6_50",        "DICT_6X6_100",
      "DICT_6X6_250",       "DICT_6X6_1000",       "DICT_7X7_50",        "DICT_7X7_100",       "DICT_7X7_250",
      "DICT_7X7_1000",      "DICT_ARUCO_ORIGINAL", "DICT_APRILTAG_16h5", "DICT_APRILTAG_25h9", "DICT_APRILTAG_36h10",
      "DICT_APRILTAG_36h11"};
  return names;
}

cv::Ptr<cv::aruco::Dictionary> arucoDictionary(const std::string& name) {
  const auto& names = arucoDictionaryNames();
  for (size_t k = 0; k < names.size(); ++k) {
    if (names[k] == name) return cv::aruco::getPredefinedDictionary(static_cast<int>(k));
  }
  std::string known;
  for (const auto& n : names) known += (known.empty() ? "" : ", ") + n;
  throw HandEyeError("unknown ArUco dictionary '" + name + "' (expected one of " + known + ")");
}

MarkerBitmap markerBitmap(const cv::aruco::Dictionary& dictionary, int id) {
  MarkerBitmap bitmap;
  bitmap.size = dictionary.markerSize + 2;
  cv::Mat image;
  dictionary.drawMarker(id, bitmap.size, image, 1);  // one pixel per cell
  bitmap.black.resize(bitmap.size * bitmap.size);
  for (int y = 0; y < bitmap.size; ++y)
    for (int x = 0; x < bitmap.size; ++x) bitmap.black[y * bitmap.size + x] = image.at<uint8_t>(y, x) < 128;
  return bitmap;
}

}  // namespace detail
}  // namespace handeye_ata
