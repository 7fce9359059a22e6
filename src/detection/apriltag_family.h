// Private: libapriltag tag families by name, owned by a unique_ptr that calls the family's destroy function.
#pragma once

#include <memory>
#include <string>
#include <vector>

extern "C" {
#include <apriltag/apriltag.h>
}

namespace handeye_ata {
namespace detail {

struct FamilyDeleter {
  void (*destroy)(apriltag_family_t*) = nullptr;
  void operator()(apriltag_family_t* f) const {
    if (f && destroy) destroy(f);
  }
};
using FamilyPtr = std::unique_ptr<apriltag_family_t, FamilyDeleter>;

/// Creates the named family (one of aprilTagFamilies()); throws HandEyeError for another name.
FamilyPtr createFamily(const std::string& name);

/// Cells of tag `id` as libapriltag draws it (apriltag_to_image): `size` x `size` cells, row-major,
/// true = black. The black square is the `border` x `border` cells starting at cell `offset`.
struct TagBitmap {
  int size = 0;
  int offset = 0;
  int border = 0;
  std::vector<bool> black;
};
TagBitmap tagBitmap(apriltag_family_t* family, int id);

}  // namespace detail
}  // namespace handeye_ata
