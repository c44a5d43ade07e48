// Stratified sample pairs for visibility, written once in the common subset of C++ and OpenCL C.
//
// Sample k of the n on an element pair is computed from (pair, k) alone, with no state, so a
// kernel can draw any ray independently and the CPU reference draws exactly the same points:
// the jitter values are multiples of 2^-24, exact in float and double alike.
#ifndef RADIOSITY_SAMPLING_H
#define RADIOSITY_SAMPLING_H

#ifdef __OPENCL_VERSION__
typedef ulong vs_u64;
typedef uint vs_u32;
#define VS_FN inline
#else
#include <cstdint>
namespace radiosity {
typedef uint64_t vs_u64;
typedef uint32_t vs_u32;
#define VS_FN inline
#endif

// The output function of SplitMix64 (Steele, Lea and Flood, OOPSLA 2014) applied to a counter.
VS_FN vs_u64 vs_mix(vs_u64 z) {
  z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9UL;
  z = (z ^ (z >> 27)) * 0x94d049bb133111ebUL;
  return z ^ (z >> 31);
}

// The seed of an unordered element pair: both orders draw the same rays.
VS_FN vs_u64 vs_pair_seed(vs_u32 a, vs_u32 b) {
  vs_u32 low = a < b ? a : b;
  vs_u32 high = a < b ? b : a;
  return ((vs_u64)low << 32) ^ (vs_u64)high;
}

// A uniform number in [0, 1) with 24 bits: stream `stream` of the pair, draw `k`.
VS_FN float vs_uniform(vs_u64 seed, vs_u32 stream, vs_u32 k) {
  vs_u64 counter =
      seed * 0x9e3779b97f4a7c15UL + ((vs_u64)k * 8 + stream + 1) * 0xd1b54a32d192ed03UL;
  return (float)(vs_mix(counter) >> 40) * (1.0f / 16777216.0f);
}

VS_FN vs_u32 vs_gcd(vs_u32 a, vs_u32 b) {
  while (b != 0) {
    vs_u32 t = a % b;
    a = b;
    b = t;
  }
  return a;
}

// One element's n-rooks pattern on a pair: row stratum k takes column (step k + shift) mod n,
// step coprime to n (a shifted rank-1 lattice), drawn per pair and element. It does not depend
// on k, so a caller that draws all n samples computes it once.
typedef struct {
  vs_u32 step, shift;
} vs_rooks;

VS_FN vs_rooks vs_rook_pattern(vs_u64 seed, vs_u32 side, vs_u32 n) {
  vs_u64 h = vs_mix(seed ^ (0x632be59bd9b4e019UL * (4 * side + 3)));
  vs_rooks rooks;
  rooks.step = (vs_u32)(h % n);
  rooks.shift = (vs_u32)((h >> 32) % n);
  if (rooks.step == 0) rooks.step = 1;
  while (vs_gcd(rooks.step, n) != 1) rooks.step = rooks.step + 1 < n ? rooks.step + 1 : 1;
  return rooks;
}

// Sample k of n on element `side` (0 or 1) of the pair, whose pattern is `rooks`: (u, v) in
// [0,1)^2, one per row and column stratum.
VS_FN void vs_sample_uv_with(vs_u64 seed, vs_u32 side, vs_rooks rooks, vs_u32 k, vs_u32 n,
                             float* u, float* v) {
  vs_u32 column = (vs_u32)(((vs_u64)rooks.step * k + rooks.shift) % n);
  *u = ((float)k + vs_uniform(seed, 4 * side, k)) / (float)n;
  *v = ((float)column + vs_uniform(seed, 4 * side + 1, k)) / (float)n;
}

// Sample k of n on both elements of the pair: (u_low, v_low) on side 0, (u_high, v_high) on
// side 1, each side's pattern drawn once by the caller (rooks[side] = vs_rook_pattern).
VS_FN void vs_sample_pair(vs_u64 seed, const vs_rooks* rooks, vs_u32 k, vs_u32 n, float* u_low,
                          float* v_low, float* u_high, float* v_high) {
  vs_sample_uv_with(seed, 0, rooks[0], k, n, u_low, v_low);
  vs_sample_uv_with(seed, 1, rooks[1], k, n, u_high, v_high);
}

// The same for one sample alone.
VS_FN void vs_sample_uv(vs_u64 seed, vs_u32 side, vs_u32 k, vs_u32 n, float* u, float* v) {
  vs_sample_uv_with(seed, side, vs_rook_pattern(seed, side, n), k, n, u, v);
}

#ifndef __OPENCL_VERSION__
}  // namespace radiosity
#endif

#endif  // RADIOSITY_SAMPLING_H
