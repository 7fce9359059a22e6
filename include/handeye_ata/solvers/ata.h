// Adjoint Transformation Algorithm (Pachtrachai et al. 2018, Algorithm 1).
//
// Frames: see solver.h (X = camera_T_parent, A X = X B, A = camera motion, B = robot motion).
// Starting from X0 (identity, or any other method's answer via SolverOptions::initial_camera_T_parent),
// alternate
//   rotation:     the last right singular vector of Eq. 9 (Eq. 8 per motion) stacked with Eq. 16 per
//                 motion, which uses the current t_X;
//   translation:  least squares of Eq. 17, [w_A]_x t_X = R_X v_B - v_A, with the new R_X;
// until the rotation change (rad) and the relative translation change both stay below the tolerance for
// the configured number of consecutive iterations, or the iteration cap is reached.
//
// Weighting and unit invariance: Eq. 8 rows are unitless and Eq. 16 rows are lengths, so stacking them
// unweighted (as the authors' toolbox does) gives a different rotation in metres than in millimetres.
// Here the Eq. 16 block is multiplied by w = ata_twist_weight * sqrt(E8 / E16), where E8 and E16 are the
// sums of squared residuals of the two blocks at the current estimate: each block is weighted by the
// inverse of its own residual level, an estimate of its noise, as maximum likelihood weights independent
// rows. w has units of 1/length, so rescaling every length by k rescales w by 1/k and leaves the stacked
// system, the rotation and the iteration count unchanged (t_X scales by k).
// Start: without a given starting point, the first rotation step uses Eq. 9 alone. Eq. 16 evaluated at
// t_X = 0 is wrong by the whole lever arm; when the camera is far from the parent frame (camodocal's
// example: 1.5 m) its residual ratio is no noise estimate and the weighted first step landed 173 deg
// from the answer, at a wrong fixed point. From Eq. 9's rotation and Eq. 17's translation the weights
// are meaningful and the iteration reaches the fixed point it reaches from any other method's answer.
// AtaWeighting::LengthScale is the simpler alternative w = ata_twist_weight / s with s the RMS motion
// translation (common.h); also unit-invariant, but it over-weights Eq. 16 when translations are small
// (paper protocol, 60 seeded trials: median 1.51 deg against 0.65 deg for the residual weighting).
// The translation change of the convergence test is |dt| / s, unit-free as well.
#pragma once

#include "handeye_ata/solvers/solver.h"

namespace handeye_ata {
SolverOutput solveAta(const std::vector<Motion>& motions, const SolverOptions& options);
}
