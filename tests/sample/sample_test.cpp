#include <gtest/gtest.h>

#include <map>

#include "ultron/sample.h"

namespace ultron {
namespace {

// Each undirected edge used by exactly two triangles, in opposite directions.
bool closed_and_oriented(const Mesh& m) {
  std::map<std::pair<uint32_t, uint32_t>, int> directed;
  for (size_t t = 0; t < m.triangle_count(); ++t)
    for (int k = 0; k < 3; ++k) ++directed[{m.triangles[3 * t + k], m.triangles[3 * t + (k + 1) % 3]}];
  for (const auto& [edge, count] : directed) {
    if (count != 1) return false;
    auto it = directed.find({edge.second, edge.first});
    if (it == directed.end() || it->second != 1) return false;
  }
  return true;
}

TEST(Sample, ConstantKeepsConnectivityAndMoves) {
  SampleOptions o;
  Mesh a = make_sample_frame(o, 0), b = make_sample_frame(o, 10);
  EXPECT_TRUE(validate_mesh(a).ok());
  EXPECT_TRUE(same_connectivity(a, b));
  EXPECT_NE(a.positions, b.positions);
  EXPECT_GT(a.vertex_count(), 5000u);
  EXPECT_LT(a.vertex_count(), 20000u);
  EXPECT_TRUE(closed_and_oriented(a));
}

TEST(Sample, VaryingChangesConnectivityEveryFrame) {
  SampleOptions o;
  o.kind = SampleKind::kVarying;
  Mesh prev = make_sample_frame(o, 0);
  EXPECT_TRUE(validate_mesh(prev).ok());
  EXPECT_GT(prev.vertex_count(), 5000u);
  EXPECT_LT(prev.vertex_count(), 25000u);
  EXPECT_TRUE(closed_and_oriented(prev));
  for (size_t i = 1; i < 4; ++i) {
    Mesh m = make_sample_frame(o, i);
    EXPECT_FALSE(same_connectivity(prev, m)) << "frame " << i;
    prev = std::move(m);
  }
}

TEST(Sample, Deterministic) {
  for (SampleKind kind : {SampleKind::kConstant, SampleKind::kVarying}) {
    SampleOptions o;
    o.kind = kind;
    Mesh a = make_sample_frame(o, 5), b = make_sample_frame(o, 5);
    EXPECT_EQ(a.positions, b.positions);
    EXPECT_EQ(a.triangles, b.triangles);
  }
}

TEST(Sample, ParseKind) {
  EXPECT_EQ(*parse_sample_kind("varying"), SampleKind::kVarying);
  EXPECT_FALSE(parse_sample_kind("cube").ok());
}

}  // namespace
}  // namespace ultron
