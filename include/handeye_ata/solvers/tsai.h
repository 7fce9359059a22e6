// Tsai & Lenz (1989), "A new technique for fully autonomous and efficient 3D robotics hand/eye
// calibration": rotation from the modified Rodrigues vectors of the motions, then translation by
// linear least squares. Frames: see solver.h (X = camera_T_parent, A X = X B).
#pragma once

#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {
SolverOutput solveTsai(const std::vector<Motion>& motions, const SolverOptions& options);
}
