// The kernels of the solvers on a uniform mesh (kernels/formfactor_matrix.cl, jacobi.cl,
// progressive.cl), each bound by the names of its argument list (shared/uniform_kernel_args.h).
#pragma once

#include "shared/uniform_kernel_args.h"
#include "solve/opencl/kernel_binding.h"

namespace radiosity {

KERNEL_SIGNATURE(FormFactorMatrix, formfactor_matrix, FORMFACTOR_MATRIX_ARGS);
KERNEL_SIGNATURE(JacobiSweep, jacobi_sweep, JACOBI_SWEEP_ARGS);
KERNEL_SIGNATURE(JacobiAmbient, jacobi_ambient, JACOBI_AMBIENT_ARGS);
KERNEL_SIGNATURE(SelectInGroups, select_in_groups, SELECT_IN_GROUPS_ARGS);
KERNEL_SIGNATURE(SelectShooter, select_shooter, SELECT_SHOOTER_ARGS);
KERNEL_SIGNATURE(Shoot, shoot, SHOOT_ARGS);
KERNEL_SIGNATURE(UnshotPower, unshot_power, UNSHOT_POWER_ARGS);

}  // namespace radiosity
