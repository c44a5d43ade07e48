// Kernel argument lists, written once for both sides of a launch: the OpenCL C signatures
// (PARAMS_OF) and the host's binding by name (host/solve/opencl/kernel_binding.h), so that a
// signature and its launches cannot drift apart.
//
// A list is a function-like macro of three item macros, its items separated by commas:
// V(type, name) an argument by value, R(type, name) a buffer the kernel only reads
// (__global const type *), W(type, name) a buffer it writes (__global type *). A list may hold
// other lists (passing V, R, W on). Types are OpenCL C scalar and vector names whose cl_ form
// the host has: int, uint, uchar, float, float2, float4, float8.
#ifndef RADIOSITY_KERNEL_ARGS_H
#define RADIOSITY_KERNEL_ARGS_H

// A mesh on the device (structure of arrays, one entry per element or node).
#define MESH_ARGS(V, R, W)                                                             \
  R(float4, corners), R(int, corner_counts), R(float4, normals), R(float4, centroids), \
      R(float, areas), R(int, surfaces)

// The BVH over the input polygons (PolygonBvh's flat arrays) in two buffers, so that a launch
// binds two memory objects for it instead of eight (each one costs the host time on some
// drivers). bvh_vectors holds each node's lower and upper corner side by side, then the face
// planes, then the edge planes; bvh_indices holds a header of where the arrays begin (BVH_*_AT
// of common.cl, as DeviceBvh writes it), then each node's (first, count) pair, the polygon
// order, each polygon's first face (one past the last at the end) and each face's (first edge,
// count).
#define BVH_ARGS(V, R, W) R(float4, bvh_vectors), R(int, bvh_indices)

// How an F is computed (FormFactorKind, receiver samples) and how many rays its V takes.
#define FORM_FACTOR_SETTING_ARGS(V, R, W) \
  V(int, form_factor_kind), V(int, receiver_samples), V(int, rays)

// What a coupling of the uniform mesh's solvers reads (element_coupling of common.cl): the
// mesh, the BVH and each element's near-field scale (RadiosityProblem::near_scale).
#define COUPLING_ARGS(V, R, W) MESH_ARGS(V, R, W), BVH_ARGS(V, R, W), R(float, near_scales)

#ifdef __OPENCL_VERSION__
#define ARG_PARAM_VALUE(type, name) type name
#define ARG_PARAM_READ(type, name) __global const type *name
#define ARG_PARAM_WRITE(type, name) __global type *name
#define ARG_NAME(type, name) name
// The parameters of a list, for a signature, and their names, to pass them on to a function
// whose signature has the list.
#define PARAMS_OF(list) list(ARG_PARAM_VALUE, ARG_PARAM_READ, ARG_PARAM_WRITE)
#define NAMES_OF(list) list(ARG_NAME, ARG_NAME, ARG_NAME)
#endif

#endif  // RADIOSITY_KERNEL_ARGS_H
