// The block Cholesky factorization (tracking/block_cholesky.h) against
// Eigen's dense LLT on random sparse positive definite block matrices, its
// elimination order on a pattern where the order decides the fill, and the
// errors it reports.
#include <gtest/gtest.h>

#include <Eigen/Cholesky>
#include <algorithm>
#include <random>
#include <set>

#include "block_cholesky.h"

namespace ultron::tracking {
namespace {

constexpr int K = BlockCholesky::kSize;
using Block = BlockCholesky::Block;
using Pairs = std::vector<std::pair<uint32_t, uint32_t>>;

// A random pattern on n nodes: every diagonal, a chain, and `extra` random
// pairs, shuffled so that the input order is not the node order.
Pairs random_pattern(uint32_t n, int extra, std::mt19937& rng) {
  std::set<std::pair<uint32_t, uint32_t>> set;
  for (uint32_t j = 0; j < n; ++j) set.insert({j, j});
  for (uint32_t j = 0; j + 1 < n; ++j) set.insert({j, j + 1});
  std::uniform_int_distribution<uint32_t> node(0, n - 1);
  for (int i = 0; i < extra; ++i) {
    const uint32_t a = node(rng), b = node(rng);
    set.insert({std::min(a, b), std::max(a, b)});
  }
  Pairs pairs(set.begin(), set.end());
  std::shuffle(pairs.begin(), pairs.end(), rng);
  return pairs;
}

// Random values on the pattern, made positive definite by a dominant
// diagonal; the dense matrix they stand for.
std::vector<Block> random_values(uint32_t n, const Pairs& pairs, std::mt19937& rng, Eigen::MatrixXd* dense) {
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<Block> values(pairs.size());
  dense->setZero(K * n, K * n);
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto [j, k] = pairs[i];
    for (int r = 0; r < K; ++r)
      for (int c = 0; c < K; ++c) values[i](r, c) = u(rng);
    if (j == k) {
      values[i] = (values[i] + values[i].transpose()).eval();
      continue;
    }
    dense->block<K, K>(K * j, K * k) = values[i];
    dense->block<K, K>(K * k, K * j) = values[i].transpose();
  }
  // Diagonal blocks last: dominant over their row's off-diagonal blocks.
  for (size_t i = 0; i < pairs.size(); ++i) {
    const auto [j, k] = pairs[i];
    if (j != k) continue;
    const double row_sum = dense->middleRows(K * j, K).cwiseAbs().sum();
    values[i].diagonal().array() += row_sum + 12.0;
    dense->block<K, K>(K * j, K * j) = values[i];
  }
  return values;
}

TEST(BlockCholesky, SolvesLikeADenseFactorization) {
  std::mt19937 rng(7);
  for (uint32_t n : {1u, 2u, 9u, 40u}) {
    const Pairs pairs = random_pattern(n, int(2 * n), rng);
    BlockCholesky chol;
    ASSERT_TRUE(chol.analyze(n, pairs).ok());
    // Twice on the same pattern: a new factorization replaces the last.
    for (int round = 0; round < 2; ++round) {
      Eigen::MatrixXd dense;
      const std::vector<Block> values = random_values(n, pairs, rng, &dense);
      ASSERT_TRUE(chol.factorize(values).ok());
      const Eigen::VectorXd b = Eigen::VectorXd::Random(K * n);
      Eigen::VectorXd x;
      ASSERT_TRUE(chol.solve(b, &x).ok());
      const Eigen::VectorXd expected = dense.llt().solve(b);
      EXPECT_LT((x - expected).cwiseAbs().maxCoeff(), 1e-12 * std::max(1.0, expected.cwiseAbs().maxCoeff()))
          << "n=" << n << " round " << round;
      EXPECT_LT((dense * x - b).norm(), 1e-10 * b.norm());
    }
  }
}

TEST(BlockCholesky, ReadsOnlyTheUpperTriangleOfADiagonalBlock) {
  std::mt19937 rng(11);
  const uint32_t n = 12;
  const Pairs pairs = random_pattern(n, 10, rng);
  Eigen::MatrixXd dense;
  std::vector<Block> values = random_values(n, pairs, rng, &dense);
  for (size_t i = 0; i < pairs.size(); ++i)
    if (pairs[i].first == pairs[i].second) values[i].triangularView<Eigen::StrictlyLower>().setConstant(1e6);
  BlockCholesky chol;
  ASSERT_TRUE(chol.analyze(n, pairs).ok());
  ASSERT_TRUE(chol.factorize(values).ok());
  const Eigen::VectorXd b = Eigen::VectorXd::Random(K * n);
  Eigen::VectorXd x;
  ASSERT_TRUE(chol.solve(b, &x).ok());
  EXPECT_LT((dense * x - b).norm(), 1e-10 * b.norm());
}

// A star: one node joined to all the others. Eliminated first, the hub
// would join every leaf to every other (n(n-1)/2 blocks of fill); the
// elimination order takes it last and L keeps the input's n - 1 blocks.
TEST(BlockCholesky, OrdersTheEliminationToAvoidFill) {
  const uint32_t n = 30;
  Pairs pairs;
  for (uint32_t j = 0; j < n; ++j) pairs.push_back({j, j});
  for (uint32_t j = 1; j < n; ++j) pairs.push_back({0, j});
  BlockCholesky chol;
  ASSERT_TRUE(chol.analyze(n, pairs).ok());
  EXPECT_EQ(chol.factor_blocks(), n - 1);
  std::mt19937 rng(3);
  Eigen::MatrixXd dense;
  ASSERT_TRUE(chol.factorize(random_values(n, pairs, rng, &dense)).ok());
  const Eigen::VectorXd b = Eigen::VectorXd::Random(K * n);
  Eigen::VectorXd x;
  ASSERT_TRUE(chol.solve(b, &x).ok());
  EXPECT_LT((dense * x - b).norm(), 1e-10 * b.norm());
}

TEST(BlockCholesky, ReportsWhatItCannotFactorOrSolve) {
  BlockCholesky chol;
  EXPECT_FALSE(chol.analyze(3, {{0, 0}, {1, 0}}).ok());  // below the diagonal
  EXPECT_FALSE(chol.analyze(3, {{0, 0}, {1, 3}}).ok());  // out of range
  const Pairs pairs = {{0, 0}, {1, 1}, {0, 1}};
  ASSERT_TRUE(chol.analyze(2, pairs).ok());
  Eigen::VectorXd x;
  EXPECT_FALSE(chol.solve(Eigen::VectorXd::Ones(2 * K), &x).ok());  // nothing factored yet
  std::vector<Block> values(3, Block::Zero());
  EXPECT_FALSE(chol.factorize({values[0]}).ok());  // wrong count
  values[0] = Block::Identity();
  values[1] = -Block::Identity();  // negative definite
  const Status s = chol.factorize(values);
  EXPECT_FALSE(s.ok());
  EXPECT_NE(s.message().find("not positive definite"), std::string::npos) << s.message();
  EXPECT_FALSE(chol.solve(Eigen::VectorXd::Ones(2 * K), &x).ok());  // the failed factor is not used
  values[1] = Block::Identity();
  ASSERT_TRUE(chol.factorize(values).ok());
  EXPECT_FALSE(chol.solve(Eigen::VectorXd::Ones(K), &x).ok());  // wrong length
  ASSERT_TRUE(chol.solve(Eigen::VectorXd::Ones(2 * K), &x).ok());
  EXPECT_LT((x - Eigen::VectorXd::Ones(2 * K)).norm(), 1e-15);
}

}  // namespace
}  // namespace ultron::tracking
