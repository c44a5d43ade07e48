// Every kernel of the hierarchical solver in one program (host/solve/opencl/hierarchy_kernels.cpp),
// so that a solve builds, or loads from the cache, one program instead of four.

#include "hierarchy_refine.cl"
#include "hierarchy_links.cl"
#include "hierarchy_merge.cl"
#include "hierarchy_solve.cl"
