#pragma once

// Two doubles or four floats in a register (SSE2 on x86, NEON on ARM), through GCC's and
// Clang's vector extensions, for code that works on items side by side without branches:
// comparisons give all-ones lanes, and `c ? a : b` picks lane by lane.

#include <cmath>
#include <cstdint>
#include <cstring>

#if defined(__SSE2__)
#include <emmintrin.h>
#endif

namespace planegrip {

using V2d = double __attribute__((vector_size(16)));

/// Lane-wise square root.
inline V2d Sqrt2(V2d v) {
#if defined(__SSE2__)
  return reinterpret_cast<V2d>(_mm_sqrt_pd(reinterpret_cast<__m128d>(v)));
#else
  return V2d{std::sqrt(v[0]), std::sqrt(v[1])};
#endif
}

using V4f = float __attribute__((vector_size(16)));
using V4i = int32_t __attribute__((vector_size(16)));

/// Four floats from memory, aligned or not.
inline V4f Load4(const float* p) {
  V4f v;
  std::memcpy(&v, p, sizeof v);
  return v;
}
/// The lanes of `v` where `mask` is all ones, +0 elsewhere (a NaN lane is masked away, not
/// multiplied by zero).
inline V4f Keep4(V4f v, V4i mask) { return reinterpret_cast<V4f>(reinterpret_cast<V4i>(v) & mask); }
/// Lane-wise absolute value.
inline V4f Abs4(V4f v) {
  return reinterpret_cast<V4f>(reinterpret_cast<V4i>(v) &
                               V4i{0x7fffffff, 0x7fffffff, 0x7fffffff, 0x7fffffff});
}
/// Whether any lane of a comparison's result is set.
inline bool Any4(V4i mask) {
  uint64_t halves[2];
  std::memcpy(halves, &mask, sizeof halves);
  return (halves[0] | halves[1]) != 0;
}

}  // namespace planegrip
