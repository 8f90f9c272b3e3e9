// The traversal's parallelograms (format-spec/codec.md, "Traversal"): which
// triangle pairs give one, and that bad connectivity cannot blow them up.
#include <gtest/gtest.h>

#include <vector>

#include "traversal.h"

namespace ultron::codec {
namespace {

std::vector<uint32_t> parallelograms_of(const Traversal& tr, uint32_t v) {
  return std::vector<uint32_t>(tr.para.begin() + 3 * tr.para_begin[v], tr.para.begin() + 3 * tr.para_begin[v + 1]);
}

TEST(Traversal, QuadGivesItsLastVertexOneParallelogram) {
  // 0-1-2 and 0-2-3 share the edge {0, 2}; breadth-first from 0 keeps the
  // point order, so 3 closes the parallelogram across it from 1.
  const Traversal tr = make_traversal(4, {0, 1, 2, 0, 2, 3});
  ASSERT_EQ(tr.order, (std::vector<uint32_t>{0, 1, 2, 3}));
  EXPECT_TRUE(parallelograms_of(tr, 0).empty());
  EXPECT_TRUE(parallelograms_of(tr, 1).empty());
  EXPECT_TRUE(parallelograms_of(tr, 2).empty());
  EXPECT_EQ(parallelograms_of(tr, 3), (std::vector<uint32_t>{0, 2, 1}));
}

TEST(Traversal, StripGivesEveryLaterVertexItsParallelograms) {
  // A strip 0..5 of four triangles: three inner edges, three parallelograms.
  const Traversal tr = make_traversal(6, {0, 1, 2, 1, 3, 2, 2, 3, 4, 3, 5, 4});
  size_t total = 0;
  for (uint32_t v = 0; v < 6; ++v) {
    const std::vector<uint32_t> p = parallelograms_of(tr, v);
    for (size_t k = 0; k < p.size(); k += 3) {
      EXPECT_LT(p[k], p[k + 1]);
      EXPECT_LT(p[k + 1], v);
      EXPECT_LT(p[k + 2], v);
    }
    total += p.size() / 3;
  }
  EXPECT_EQ(total, 3u);
}

TEST(Traversal, NonManifoldAndDegenerateEdgesGiveNone) {
  // Three triangles on the edge {0, 1}, a degenerate one and a duplicate:
  // none of it is a parallelogram, however many triangles the fan has.
  std::vector<uint32_t> fan;
  for (uint32_t k = 2; k < 200; ++k) fan.insert(fan.end(), {0, 1, k});
  fan.insert(fan.end(), {0, 0, 1});
  const Traversal tr = make_traversal(200, fan);
  EXPECT_TRUE(tr.para.empty());
  const Traversal twice = make_traversal(3, {0, 1, 2, 0, 1, 2});
  EXPECT_TRUE(twice.para.empty());
}

}  // namespace
}  // namespace ultron::codec
