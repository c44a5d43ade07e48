// The ambient correction of an iterative solve, written once in the common subset of C++ and
// OpenCL C.
//
// In a bright closed room B = E + rho K B converges slowest along constant radiosity: a sweep
// removes only the fraction 1 - rho of an error that is the same everywhere, so rho = 0.99
// takes about 900 sweeps to 1e-4. After each sweep the solvers add the ambient step, a
// coarse-grid correction over that one vector (a two-grid method whose coarse space is the
// constant; Cohen, Chen, Wallace and Greenberg 1988 estimate the same ambient term for display).
// The sweep's step r = B_new - B_old is the residual of B_old, and the constant error c that
// leaves the area-weighted residual zero solves sum A (1 - rho kappa) c = sum A r, kappa the
// element's total coupling sum_j K_ij (1 in a closed room). Adding c to B_old before the sweep
// would have added c rho kappa after it, so that is what each element gets, per channel: an
// element that receives nothing (kappa 0) gets nothing. The fixed point is unchanged (c is 0
// there) and the other error components decay as fast as before: the closed cube at rho 0.99
// takes about a dozen sweeps.
//
// The including code provides ff_real and FF_FN (formfactor.h, which kernels receive first).
#ifndef RADIOSITY_AMBIENT_CORRECTION_H
#define RADIOSITY_AMBIENT_CORRECTION_H

#include "shared/formfactor.h"

#ifndef __OPENCL_VERSION__
namespace radiosity {
#endif

// Below this fraction of the area the light that leaves a room (sum A (1 - rho kappa)) is too
// small to divide by: a closed room of rho = 1 has no finite solution, and the correction is
// left out.
#define AMBIENT_MIN_ESCAPE ((ff_real)1e-6)

// The ambient scale c of one channel from the sweep's sums over the elements (the leaves of a
// hierarchy): step_power = sum A (B_new - B_old), escape = sum A (1 - rho kappa), area = sum A.
// Each element then gets c rho kappa.
FF_FN ff_real ambient_scale(ff_real step_power, ff_real escape, ff_real area) {
  if (!(escape > AMBIENT_MIN_ESCAPE * area)) return (ff_real)0;
  return step_power / escape;
}

// A value (B, or t B) after the ambient step of scale c with gain g (rho kappa, or t rho kappa):
// never below 0. Where the scene's B is falling, c is negative, and a leaf that receives almost
// nothing would go below zero (-1e-10 of the lamp at the far end of a 1000:1 corridor).
FF_FN ff_real ambient_step_of(ff_real value, ff_real scale, ff_real gain) {
  return fmax(value + scale * gain, (ff_real)0);
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_AMBIENT_CORRECTION_H
