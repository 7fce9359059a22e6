// Park & Martin (1994), "Robot sensor calibration: solving AX = XB on the Euclidean group":
// R_X = (M^T M)^(-1/2) M^T with M = sum beta alpha^T over the rotation logs alpha = log R_A,
// beta = log R_B, then translation by linear least squares. Frames: see solver.h.
#pragma once

#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {
SolverOutput solvePark(const std::vector<Motion>& motions, const SolverOptions& options);
}
