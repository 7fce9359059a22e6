// Improved dual quaternion method of Malti & Barreto (2010), "Robust hand-eye calibration for computer
// aided medical endoscopy": the rotation quaternion q is the last right singular vector of the stacked
// Eq. 8 blocks L; the dual part solves L q' = -L' q in least squares (L' is Eq. 8 built from the motions'
// dual parts), and t = 2 q' q*. Frames: see solver.h.
#pragma once

#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {
SolverOutput solveIdq(const std::vector<Motion>& motions, const SolverOptions& options);
}
