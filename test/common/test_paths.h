// Where the tests find the package's files and its built tools.
//
// The paths are those of this checkout, known when the build is configured. They are compiled into one source,
// test_paths.cpp, and into no other: every other test source then compiles to the same object in any clone of the
// repository, so a compiler cache (ccache, which `make` uses) shares them between clones.
#pragma once

#include <string>

namespace handeye_ata {
namespace test {

/// The package's source folder (config/, test/data/ ... are under it).
std::string packageDir();

/// An executable of the package as built (e.g. toolPath("handeye_calibrate")).
std::string toolPath(const std::string& name);

}  // namespace test
}  // namespace handeye_ata
