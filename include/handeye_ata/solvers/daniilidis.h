// Daniilidis (1999), "Hand-eye calibration using dual quaternions": rotation and translation together,
// from the two-dimensional null space of the stacked 6x8 dual-quaternion constraints, fixed by the
// unit dual quaternion conditions. Frames: see solver.h.
#pragma once

#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {
SolverOutput solveDaniilidis(const std::vector<Motion>& motions, const SolverOptions& options);
}
