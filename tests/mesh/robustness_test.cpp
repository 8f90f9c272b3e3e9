// Mesh readers on inputs the fuzzers found (fuzz/README.md): each test is the
// smallest form of one finding, so it stays fixed in every build.
#include <gtest/gtest.h>

#include <chrono>

#include "ultron/obj.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

Result<Frame> obj(const std::string& text) { return read_obj(text.data(), text.size(), "t.obj"); }

// fuzz_obj: a skipped face (two corners) made vertices with UVs that no face
// used, which the writer could not say: read(write(read(x))) != read(x).
TEST(MeshRobustness, ObjFaceOfTwoCornersMakesNoVertex) {
  auto f = obj("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 1\nf 1/2 2/2\nf 1 2 3\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->faces_skipped, 1u);
  EXPECT_EQ(f->mesh.vertex_count(), 3u);
  EXPECT_FALSE(f->mesh.has_uvs());
  const std::string text = write_obj(f->mesh);
  auto back = obj(text);
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->mesh.positions, f->mesh.positions);
  EXPECT_EQ(back->mesh.triangles, f->mesh.triangles);
  EXPECT_EQ(back->mesh.uvs, f->mesh.uvs);
}

// fuzz_obj: a NaN vertex colour was converted to a byte (undefined behaviour).
TEST(MeshRobustness, ObjNonFiniteVertexColourIsAnError) {
  for (const char* bad : {"nan", "inf", "-inf"}) {
    auto f = obj(std::string("v 0 0 0 1 ") + bad + " 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_EQ(f.status().message(), "t.obj: line 1: non-finite vertex colour");
  }
}

// QA: a leading '+' (strtod takes it, "%+f" writes it) was refused, and
// so was a comment after a face where one after a vertex was taken.
TEST(MeshRobustness, PlusSignsAndTrailingCommentsAreNumbersAndComments) {
  auto f = obj("v +1 0 0 # c\nv 0 +1.5 0\nv 0 0 +.5\nf 1 2 3 # a comment\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.positions, (std::vector<float>{1, 0, 0, 0, 1.5f, 0, 0, 0, 0.5f}));
  EXPECT_EQ(f->mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
  for (const char* bad : {"v ++1 0 0\n", "v +-1 0 0\n", "v + 0 0\n"}) EXPECT_FALSE(obj(bad).ok()) << bad;
  const std::string ply =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nend_header\n+1 0 0\n0 +2 0\n0 0 +3e0\n3 0 +1 2\n";
  auto p = read_ply(reinterpret_cast<const uint8_t*>(ply.data()), ply.size(), "t.ply");
  ASSERT_TRUE(p.ok()) << p.status().message();
  EXPECT_EQ(p->mesh.positions, (std::vector<float>{1, 0, 0, 0, 2, 0, 0, 0, 3}));
  EXPECT_EQ(p->mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
  const std::string twice = ply.substr(0, ply.find("+1 0 0")) + "++1 0 0\n0 2 0\n0 0 3\n3 0 1 2\n";
  EXPECT_FALSE(read_ply(reinterpret_cast<const uint8_t*>(twice.data()), twice.size(), "t.ply").ok());
}

// An element without properties holds no bytes, whatever its count: the
// reader skips it at once instead of counting to 2^64 (a hang when the empty
// loop is not optimized away).
TEST(MeshRobustness, PlyElementWithoutPropertiesAndAHugeCount) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element junk 18446744073709551615\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
  const auto start = std::chrono::steady_clock::now();
  auto f = read_ply(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "t.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.triangle_count(), 1u);
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count(), 1.0);
}

// fuzz_obj: a corner with no position index ("//1") read vertex -1 (an
// out-of-bounds read).
TEST(MeshRobustness, ObjCornerWithoutAPositionIsAnError) {
  for (const char* corner : {"//1", "/1", "/1/1"}) {
    auto f = obj(std::string("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvn 0 0 1\nf 1 2 ") + corner + "\n");
    ASSERT_FALSE(f.ok()) << corner;
    EXPECT_EQ(f.status().message(), "t.obj: line 6: face corner without a position index") << corner;
  }
}

// fuzz_ply (UBSan): the values of every face list were converted to int64,
// also those of a float list that is not the vertex indices (a texcoord
// list), where 1e30 or NaN does not fit: undefined behaviour (caught in
// build-asan). Only the index list is converted now.
TEST(MeshRobustness, PlyFloatListInAFaceIsSkipped) {
  const std::string text =
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face 1\nproperty list uchar int vertex_indices\nproperty list uchar float texcoord\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2 3 1e30 nan -1e300\n";
  auto f = read_ply(reinterpret_cast<const uint8_t*>(text.data()), text.size(), "t.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.triangles, (std::vector<uint32_t>{0, 1, 2}));
}

}  // namespace
}  // namespace ultron
