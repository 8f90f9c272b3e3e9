#include "block_cholesky.h"

#include <Eigen/Cholesky>
#include <Eigen/OrderingMethods>
#include <Eigen/SparseCore>
#include <algorithm>
#include <string>

namespace ultron::tracking {

namespace {

// Index of `row` in the ascending rows [first, last), or last.
uint32_t find_row(const uint32_t* first, const uint32_t* last, uint32_t row) {
  const uint32_t* it = std::lower_bound(first, last, row);
  return static_cast<uint32_t>((it != last && *it == row ? it : last) - first);
}

}  // namespace

Status BlockCholesky::analyze(size_t n, const std::vector<std::pair<uint32_t, uint32_t>>& pairs) {
  factored_ = false;
  for (const auto& [j, k] : pairs)
    if (!(j <= k && k < n)) return invalid_argument("block (" + std::to_string(j) + ", " + std::to_string(k) +
                                                    ") is not in the upper triangle of " + std::to_string(n));
  n_ = n;

  // Elimination order: AMD on the blocks' graph (its output lists the old
  // index of each new one).
  Eigen::SparseMatrix<double> graph(static_cast<Eigen::Index>(n), static_cast<Eigen::Index>(n));
  std::vector<Eigen::Triplet<double>> entries;
  entries.reserve(2 * pairs.size());
  for (const auto& [j, k] : pairs) {
    entries.emplace_back(j, k, 1.0);
    if (j != k) entries.emplace_back(k, j, 1.0);
  }
  graph.setFromTriplets(entries.begin(), entries.end());
  Eigen::PermutationMatrix<Eigen::Dynamic, Eigen::Dynamic, int> amd;
  Eigen::AMDOrdering<int>()(graph, amd);
  order_.assign(amd.indices().data(), amd.indices().data() + n);
  std::vector<uint32_t> position(n);
  for (uint32_t c = 0; c < n; ++c) position[order_[c]] = c;

  // The input's rows below the diagonal, per column of L.
  std::vector<std::vector<uint32_t>> input_rows(n);
  for (const auto& [j, k] : pairs) {
    const uint32_t a = position[j], b = position[k];
    if (a != b) input_rows[std::min(a, b)].push_back(std::max(a, b));
  }

  // Symbolic factorization: a column's pattern is its input rows and its
  // children's patterns (the columns whose first row below the diagonal is
  // this one) without itself. Children come before their parent.
  std::vector<std::vector<uint32_t>> pattern(n), children(n);
  for (uint32_t c = 0; c < n; ++c) {
    std::vector<uint32_t>& rows = pattern[c];
    rows = std::move(input_rows[c]);
    for (uint32_t child : children[c])
      for (uint32_t r : pattern[child])
        if (r != c) rows.push_back(r);
    std::sort(rows.begin(), rows.end());
    rows.erase(std::unique(rows.begin(), rows.end()), rows.end());
    if (!rows.empty()) children[rows.front()].push_back(c);
  }
  col_begin_.assign(n + 1, 0);
  for (uint32_t c = 0; c < n; ++c) col_begin_[c + 1] = col_begin_[c] + static_cast<uint32_t>(pattern[c].size());
  rows_.clear();
  rows_.reserve(col_begin_[n]);
  for (const auto& rows : pattern) rows_.insert(rows_.end(), rows.begin(), rows.end());

  // L(r_b, c) L(r_a, c)^T lands in column r_a at row r_b: eliminating c
  // joins every two of its rows, so that block is in r_a's pattern.
  const uint32_t* all_rows = rows_.data();
  update_begin_.assign(n + 1, 0);
  updates_.clear();
  for (uint32_t c = 0; c < n; ++c) {
    const uint32_t first = col_begin_[c], last = col_begin_[c + 1];
    for (uint32_t ia = first; ia < last; ++ia) {
      const uint32_t ra = rows_[ia];
      const uint32_t* target_first = all_rows + col_begin_[ra];
      const uint32_t* target_last = all_rows + col_begin_[ra + 1];
      for (uint32_t ib = ia + 1; ib < last; ++ib) {
        const uint32_t at = find_row(target_first, target_last, rows_[ib]);
        if (target_first + at == target_last) return invalid_argument("block pattern lost a fill-in block");
        updates_.push_back(col_begin_[ra] + at);
      }
    }
    update_begin_[c + 1] = updates_.size();
  }

  placement_.clear();
  placement_.reserve(pairs.size());
  for (const auto& [j, k] : pairs) {
    const uint32_t a = position[j], b = position[k];
    if (a == b) {
      placement_.push_back({a, true, false});
      continue;
    }
    // Upper block (rows j, columns k); L keeps (rows max, columns min).
    const uint32_t c = std::min(a, b), r = std::max(a, b);
    const uint32_t at = find_row(all_rows + col_begin_[c], all_rows + col_begin_[c + 1], r);
    placement_.push_back({col_begin_[c] + at, false, a < b});
  }
  factor_.resize(rows_.size());
  diagonal_.resize(n);
  inverse_diagonal_.resize(n);
  return ok_status();
}

Status BlockCholesky::factorize(const std::vector<Block>& values) {
  factored_ = false;
  if (values.size() != placement_.size())
    return invalid_argument("factorize: " + std::to_string(values.size()) + " blocks for a pattern of " +
                            std::to_string(placement_.size()));
  for (Block& b : factor_) b.setZero();
  for (Block& b : diagonal_) b.setZero();
  for (size_t i = 0; i < values.size(); ++i) {
    const Placement& p = placement_[i];
    if (p.diagonal) {
      diagonal_[p.slot] += values[i].selfadjointView<Eigen::Upper>();
    } else if (p.transposed) {
      factor_[p.slot] += values[i].transpose();
    } else {
      factor_[p.slot] += values[i];
    }
  }
  // Right-looking: column c is final once the columns before it have
  // subtracted their products; it then updates the columns its rows name.
  for (uint32_t c = 0; c < n_; ++c) {
    const Eigen::LLT<Block> llt(diagonal_[c]);
    if (llt.info() != Eigen::Success)
      return invalid_argument("matrix not positive definite at block " + std::to_string(order_[c]));
    inverse_diagonal_[c] = llt.matrixL().solve(Block::Identity());
    const uint32_t first = col_begin_[c], last = col_begin_[c + 1];
    const Block inverse_t = inverse_diagonal_[c].transpose();
    for (uint32_t s = first; s < last; ++s) factor_[s] = (factor_[s] * inverse_t).eval();
    const uint32_t* target = updates_.data() + update_begin_[c];  // past the end for the last columns: not read
    for (uint32_t ia = first; ia < last; ++ia) {
      const Block& la = factor_[ia];
      diagonal_[rows_[ia]].noalias() -= la * la.transpose();
      for (uint32_t ib = ia + 1; ib < last; ++ib) factor_[*target++].noalias() -= factor_[ib] * la.transpose();
    }
  }
  factored_ = true;
  return ok_status();
}

Status BlockCholesky::solve(const Eigen::VectorXd& b, Eigen::VectorXd* x) const {
  if (!factored_) return invalid_argument("solve without a factorization");
  if (b.size() != static_cast<Eigen::Index>(kSize * n_))
    return invalid_argument("solve: " + std::to_string(b.size()) + " entries for " + std::to_string(kSize * n_));
  using Segment = Eigen::Matrix<double, kSize, 1>;
  Eigen::VectorXd y(static_cast<Eigen::Index>(kSize * n_));
  for (uint32_t c = 0; c < n_; ++c) y.segment<kSize>(kSize * c) = b.segment<kSize>(kSize * size_t(order_[c]));
  // L z = P b, then L^T y = z.
  for (uint32_t c = 0; c < n_; ++c) {
    const Segment yc = inverse_diagonal_[c] * y.segment<kSize>(kSize * c);
    y.segment<kSize>(kSize * c) = yc;
    for (uint32_t s = col_begin_[c]; s < col_begin_[c + 1]; ++s)
      y.segment<kSize>(kSize * size_t(rows_[s])).noalias() -= factor_[s] * yc;
  }
  for (uint32_t c = static_cast<uint32_t>(n_); c-- > 0;) {
    Segment yc = y.segment<kSize>(kSize * c);
    for (uint32_t s = col_begin_[c]; s < col_begin_[c + 1]; ++s)
      yc.noalias() -= factor_[s].transpose() * y.segment<kSize>(kSize * size_t(rows_[s]));
    y.segment<kSize>(kSize * c) = inverse_diagonal_[c].transpose() * yc;
  }
  x->resize(y.size());
  for (uint32_t c = 0; c < n_; ++c) x->segment<kSize>(kSize * size_t(order_[c])) = y.segment<kSize>(kSize * c);
  return ok_status();
}

}  // namespace ultron::tracking
