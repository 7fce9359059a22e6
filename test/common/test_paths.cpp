#include "test_paths.h"

namespace handeye_ata {
namespace test {

std::string packageDir() { return HANDEYE_TEST_PACKAGE_DIR; }

std::string toolPath(const std::string& name) { return std::string(HANDEYE_TEST_TOOLS_DIR) + "/" + name; }

}  // namespace test
}  // namespace handeye_ata
