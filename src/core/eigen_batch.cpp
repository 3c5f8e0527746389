#include "planegrip/core/eigen_batch.hpp"

#include <Eigen/Core>
#include <cmath>
#include <cstring>
#include <limits>

#include "planegrip/core/plane.hpp"
#include "planegrip/core/vector_registers.hpp"

namespace planegrip {

void SolveEigenBatch(double* b, size_t s, int count, int newton_steps, double relative_tolerance) {
  if (count % 2 == 1) {  // pad with the identity, a harmless matrix
    for (int f = kBatchM00; f <= kBatchLimit; ++f) {
      b[f * s + count] = f <= kBatchM22 || f == kBatchLimit ? 1.0 : 0.0;
    }
  }
  const auto load = [&](int field, int i) {
    V2d v;
    std::memcpy(&v, b + field * s + i, sizeof v);
    return v;
  };
  const auto store = [&](int field, int i, V2d v) { std::memcpy(b + field * s + i, &v, sizeof v); };
  const V2d zero{0.0, 0.0}, nan = zero + std::numeric_limits<double>::quiet_NaN();
  for (int i = 0; i < count; i += 2) {
    const V2d a = load(kBatchM00, i), bb = load(kBatchM11, i), c = load(kBatchM22, i);
    const V2d d = load(kBatchM01, i), e = load(kBatchM12, i), f = load(kBatchM02, i);
    const V2d trace = a + bb + c;
    const V2d minors = a * bb + bb * c + a * c - d * d - e * e - f * f;
    const V2d det = a * (bb * c - e * e) - d * (d * c - e * f) + f * (d * e - bb * f);
    V2d t = zero, step = zero;
    for (int iteration = 0; iteration < newton_steps; ++iteration) {
      const V2d p = ((trace - t) * t - minors) * t + det;
      const V2d slope = (2.0 * trace - 3.0 * t) * t - minors;
      step = -p / slope;
      t += step;
    }
    const auto rank_two = trace > zero && minors > 1e-12 * trace * trace;
    store(kBatchLambda0, i, rank_two ? t : nan);
    store(kBatchStep, i, step);
  }
  // The few within their limit that have not settled go on one by one.
  for (int i = 0; i < count; ++i) {
    double& lambda = b[kBatchLambda0 * s + i];
    const double limit = b[kBatchLimit * s + i];
    if (!(lambda <= limit) || std::abs(b[kBatchStep * s + i]) <= relative_tolerance * lambda) {
      continue;
    }
    Eigen::Matrix3d m;
    m << b[kBatchM00 * s + i], b[kBatchM01 * s + i], b[kBatchM02 * s + i], b[kBatchM01 * s + i],
        b[kBatchM11 * s + i], b[kBatchM12 * s + i], b[kBatchM02 * s + i], b[kBatchM12 * s + i],
        b[kBatchM22 * s + i];
    const SmallestEigenpair eigen = ComputeSmallestEigenpair(m, limit, 16, relative_tolerance);
    lambda = eigen.valid ? eigen.smallest : std::numeric_limits<double>::quiet_NaN();
  }
  for (int i = 0; i < count; i += 2) {
    const V2d a = load(kBatchM00, i), bb = load(kBatchM11, i), c = load(kBatchM22, i);
    const V2d d = load(kBatchM01, i), e = load(kBatchM12, i), f = load(kBatchM02, i);
    V2d t = load(kBatchLambda0, i);
    t = t > zero ? t : zero;  // also NaN to 0: lambda_0 says the matrix is rejected
    const V2d trace = a + bb + c;
    const V2d minors = a * bb + bb * c + a * c - d * d - e * e - f * f;
    // lambda_1 + lambda_2 = trace - lambda_0; lambda_1 lambda_2 = minors - lambda_0 (sum).
    const V2d sum = trace - t;
    V2d product = minors - t * sum;
    product = product > zero ? product : zero;
    V2d discriminant = 0.25 * sum * sum - product;
    discriminant = discriminant > zero ? discriminant : zero;
    const V2d largest = 0.5 * sum + Sqrt2(discriminant);
    const V2d middle = largest > zero ? product / largest : zero;
    store(kBatchLambda1, i, middle);
    store(kBatchLambda2, i, largest);
    // The vector: the largest cross product of two rows of M - lambda_0 I.
    const V2d r00 = a - t, r11 = bb - t, r22 = c - t;
    const V2d c01x = d * e - f * r11, c01y = f * d - r00 * e, c01z = r00 * r11 - d * d;
    const V2d c02x = d * r22 - f * e, c02y = f * f - r00 * r22, c02z = r00 * e - d * f;
    const V2d c12x = r11 * r22 - e * e, c12y = e * f - d * r22, c12z = d * e - r11 * f;
    const V2d n01 = c01x * c01x + c01y * c01y + c01z * c01z;
    const V2d n02 = c02x * c02x + c02y * c02y + c02z * c02z;
    const V2d n12 = c12x * c12x + c12y * c12y + c12z * c12z;
    const auto pick01 = n01 >= n02 && n01 >= n12, pick02 = !pick01 && n02 >= n12;
    const V2d nx = pick01 ? c01x : pick02 ? c02x : c12x;
    const V2d ny = pick01 ? c01y : pick02 ? c02y : c12y;
    const V2d nz = pick01 ? c01z : pick02 ? c02z : c12z;
    const V2d norm2 = pick01 ? n01 : pick02 ? n02 : n12;
    const V2d inv_norm = 1.0 / Sqrt2(norm2);  // inf for a zero vector: not finite
    store(kBatchNx, i, nx * inv_norm);
    store(kBatchNy, i, ny * inv_norm);
    store(kBatchNz, i, nz * inv_norm);
  }
}

}  // namespace planegrip
