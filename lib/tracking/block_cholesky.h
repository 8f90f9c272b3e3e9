// Sparse Cholesky factorization of a symmetric positive definite matrix made
// of dense 6x6 blocks: registration's normal matrix, one block row per
// deformation-graph node. Eigen's SimplicialLDLT works entry by entry
// through index lists; knowing the pattern by blocks, the same arithmetic
// runs as fixed-size 6x6 products, the elimination order chosen by Eigen's
// AMD on the graph of blocks. A = P^T L L^T P with L lower block-triangular.
#pragma once

#include <Eigen/Core>
#include <cstddef>
#include <cstdint>
#include <utility>
#include <vector>

#include "ultron/status.h"

namespace ultron::tracking {

class BlockCholesky {
 public:
  static constexpr int kSize = 6;
  using Block = Eigen::Matrix<double, kSize, kSize>;

  // The pattern: n block rows and columns and the blocks (j, k), j <= k < n,
  // that may be non-zero (each diagonal one among them, once each). Its
  // order is the order factorize() takes the values in.
  Status analyze(size_t n, const std::vector<std::pair<uint32_t, uint32_t>>& pairs);
  // values[i] is block pairs[i] of the upper triangle: the rows of node j,
  // the columns of node k (of a diagonal block only its upper triangle is
  // read). Fails, leaving no factor, when the matrix is not positive definite.
  Status factorize(const std::vector<Block>& values);
  // x = A^-1 b, both n * kSize long, after a successful factorize().
  Status solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) const;

  // Blocks of L below the diagonal (fill included), for tests and benchmarks.
  size_t factor_blocks() const { return rows_.size(); }

 private:
  size_t n_ = 0;
  std::vector<uint32_t> order_;     // order_[c]: the node eliminated c-th
  // Column c of L below the diagonal: rows_[col_begin_[c] .. col_begin_[c+1]),
  // ascending, and their blocks in factor_ at the same places.
  std::vector<uint32_t> col_begin_, rows_;
  // Where each input block goes: into factor_ (or the diagonal of its
  // column when diagonal_), transposed when its node order flips.
  struct Placement {
    uint32_t slot;
    bool diagonal;
    bool transposed;
  };
  std::vector<Placement> placement_;
  // For column c, the slot that L(r_b, c) L(r_a, c)^T updates for each pair
  // a < b of its rows, a major (the diagonal of r_a for a = b is implied):
  // updates_[update_begin_[c] ...).
  std::vector<size_t> update_begin_;
  std::vector<uint32_t> updates_;
  std::vector<Block> factor_, diagonal_, inverse_diagonal_;  // inverse_diagonal_: L(c, c)^-1
  bool factored_ = false;
};

}  // namespace ultron::tracking
