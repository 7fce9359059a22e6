// The one signature every hand-eye solver has, and the registry that selects a solver by name.
//
// Frames (all solvers): given motions with A = camera(j)_T_camera(i) and B = parent(j)_T_parent(i)
// (core/motions.h), a solver returns X = camera_T_parent solving A X = X B (Eq. 2).
// Adding a method touches two places: its own file and the table in registry.cpp.
#pragma once

#include <Eigen/Geometry>
#include <functional>
#include <optional>
#include <string>
#include <vector>

#include "handeye_ata/core/motions.h"

namespace handeye_ata {

enum class AtaWeighting { Residual, LengthScale };

struct SolverOptions {
  // ATA (Algorithm 1). Convergence: the rotation change (rad) and the translation change (relative to
  // the data's length scale, see ata.h) both stay below `ata_tolerance` for `ata_stable_iterations`
  // consecutive iterations; the paper uses 1e-4 and 20.
  double ata_tolerance = 1e-4;
  int ata_stable_iterations = 20;
  int ata_max_iterations = 1000;
  // How the twist rows (Eq. 16) are weighted against the quaternion rows (Eq. 8), see ata.h, and an
  // extra factor on that weight (1 = the weighting as described there).
  AtaWeighting ata_weighting = AtaWeighting::Residual;
  double ata_twist_weight = 1.0;
  // Starting point for iterative solvers (ATA); identity when unset.
  std::optional<Eigen::Isometry3d> initial_camera_T_parent;
};

struct SolverOutput {
  Eigen::Isometry3d camera_T_parent = Eigen::Isometry3d::Identity();  // X of Eq. 2
  int iterations = 0;                                                 // 0 for closed-form methods
  bool converged = true;
};

using SolverFunction = std::function<SolverOutput(const std::vector<Motion>&, const SolverOptions&)>;

/// Names of every registered solver, in a fixed order.
const std::vector<std::string>& solverNames();

/// The solver registered as `name`; throws HandEyeError listing the known names otherwise.
const SolverFunction& findSolver(const std::string& name);

}  // namespace handeye_ata
