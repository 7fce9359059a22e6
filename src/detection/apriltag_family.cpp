#include "apriltag_family.h"

#include <map>
#include <vector>

extern "C" {
#include <apriltag/common/image_u8.h>
#include <apriltag/tag16h5.h>
#include <apriltag/tag25h9.h>
#include <apriltag/tag36h10.h>
#include <apriltag/tag36h11.h>
#include <apriltag/tagStandard41h12.h>
#include <apriltag/tagStandard52h13.h>
}

#include "handeye_ata/core/error.h"
#include "handeye_ata/detection/target.h"

namespace handeye_ata {

const std::vector<std::string>& aprilTagFamilies() {
  static const std::vector<std::string> names = {"tag36h11", "tag36h10",         "tag25h9",
                                                 "tag16h5",  "tagStandard41h12", "tagStandard52h13"};
  return names;
}

namespace detail {

FamilyPtr createFamily(const std::string& name) {
  using Create = apriltag_family_t* (*)();
  using Destroy = void (*)(apriltag_family_t*);
  static const std::map<std::string, std::pair<Create, Destroy>> table = {
      {"tag36h11", {tag36h11_create, tag36h11_destroy}},
      {"tag36h10", {tag36h10_create, tag36h10_destroy}},
      {"tag25h9", {tag25h9_create, tag25h9_destroy}},
      {"tag16h5", {tag16h5_create, tag16h5_destroy}},
      {"tagStandard41h12", {tagStandard41h12_create, tagStandard41h12_destroy}},
      {"tagStandard52h13", {tagStandard52h13_create, tagStandard52h13_destroy}},
  };
  const auto it = table.find(name);
  if (it == table.end()) {
    std::string list;
    for (const auto& f : aprilTagFamilies()) list += (list.empty() ? "" : ", ") + f;
    throw HandEyeError("unknown AprilTag family '" + name + "' (expected one of " + list + ")");
  }
  return FamilyPtr(it->second.first(), FamilyDeleter{it->second.second});
}

TagBitmap tagBitmap(apriltag_family_t* family, int id) {
  if (id < 0 || static_cast<uint32_t>(id) >= family->ncodes) {
    throw HandEyeError("tag id " + std::to_string(id) + " is not in family " + family->name + " (ids 0.." +
                       std::to_string(family->ncodes - 1) + ")");
  }
  image_u8_t* im = apriltag_to_image(family, id);
  TagBitmap b;
  b.size = family->total_width;
  b.border = family->width_at_border;
  b.offset = (family->total_width - family->width_at_border) / 2;
  b.black.resize(b.size * b.size);
  for (int y = 0; y < b.size; ++y) {
    for (int x = 0; x < b.size; ++x) b.black[y * b.size + x] = im->buf[y * im->stride + x] < 128;
  }
  image_u8_destroy(im);
  return b;
}

}  // namespace detail
}  // namespace handeye_ata
