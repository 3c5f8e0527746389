#pragma once

// Two doubles in a register (SSE2 on x86, NEON on ARM), through GCC's and Clang's vector
// extensions, for code that works on two items side by side without branches: comparisons
// give all-ones lanes, and `c ? a : b` picks lane by lane.

#include <cmath>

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

}  // namespace planegrip
