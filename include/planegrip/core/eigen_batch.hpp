#pragma once

#include <cstddef>

namespace planegrip {

/// The fields of a batch of symmetric 3x3 matrices, stored field by field (structure of
/// arrays): field f of matrix i is data[f * stride + i]. In: the matrix (3 diagonal, 3
/// off-diagonal entries) and a limit on lambda_0 squared units (beyond it lambda_0 need not be
/// exact). Out: lambda_0 <= lambda_1 <= lambda_2 (lambda_0 NaN: rank below two, or NaN input),
/// the last Newton step on lambda_0, and lambda_0's unit eigenvector (unoriented; not finite
/// for a matrix with no clear one). A caller may keep its own fields after these
/// (kEigenBatchFields onwards).
enum EigenBatchField {
  kBatchM00,
  kBatchM11,
  kBatchM22,
  kBatchM01,
  kBatchM12,
  kBatchM02,
  kBatchLimit,  // in
  kBatchLambda0,
  kBatchLambda1,
  kBatchLambda2,
  kBatchStep,  // out
  kBatchNx,
  kBatchNy,
  kBatchNz,  // out
  kEigenBatchFields
};

/// The smallest eigenpair (and the other two eigenvalues) of `count` matrices of a batch, two
/// at a time (SSE2 or NEON through the compiler's vector extensions) and without branches:
/// one matrix alone is a chain of dependent divisions and square roots, and matrices side by
/// side keep the units busy. lambda_0 by `newton_steps` Newton steps on det(M - t I) from
/// t = 0 (ComputeSmallestEigenpair's method), and where that has not settled to
/// `relative_tolerance` of lambda_0 and lambda_0 is within its limit, by
/// ComputeSmallestEigenpair itself; lambda_1 and lambda_2 from the trace and the principal
/// minors; the vector as the largest cross product of two rows of M - lambda_0 I. For an odd
/// count, entry `count` of every field is overwritten (padding): the fields need room for
/// count rounded up to even.
void SolveEigenBatch(double* data, size_t stride, int count, int newton_steps,
                     double relative_tolerance);

}  // namespace planegrip
