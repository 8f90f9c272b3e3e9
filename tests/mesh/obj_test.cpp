#include <gtest/gtest.h>

#include "mesh/test_meshes.h"
#include "ultron/obj.h"

namespace ultron {
namespace {

Result<Frame> parse(const std::string& text) { return read_obj(text.data(), text.size(), "t.obj"); }

TEST(Obj, AllCornerFormsAndNegativeIndices) {
  const std::string text =
      "# comment\nmtllib x.mtl\no thing\nv 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 1 1\nvn 0 0 1\n"
      "g group\nusemtl m\ns 1\nf 1 2 3\nf 1/1 2/2 3/3\nf 1//1 2//1 3//1\nf -4/-3/-1 -3/-2/-1 -2/-1/-1\n";
  auto f = parse(text);
  ASSERT_TRUE(f.ok()) << f.status().message();
  const Mesh& m = f->mesh;
  // Four attribute combinations of the same three positions, plus the unused
  // fourth position: 13 vertices, numbered by position first.
  EXPECT_EQ(m.vertex_count(), 13u);
  EXPECT_EQ(m.triangle_count(), 4u);
  ASSERT_TRUE(m.has_uvs());
  ASSERT_TRUE(m.has_normals());
  EXPECT_EQ(std::vector<uint32_t>(m.triangles.begin(), m.triangles.begin() + 3), (std::vector<uint32_t>{0, 4, 8}));
  // The relative face resolves to positions 1-3, texture coordinates 1-3 and normal 1.
  EXPECT_EQ(std::vector<uint32_t>(m.triangles.begin() + 9, m.triangles.end()), (std::vector<uint32_t>{3, 7, 11}));
  EXPECT_EQ(m.positions[3 * 7 + 0], 1.0f);
  EXPECT_EQ(m.uvs[2 * 7 + 0], 1.0f);
  EXPECT_EQ(m.normals[3 * 7 + 2], 1.0f);
  EXPECT_EQ(m.positions[3 * 12 + 1], 1.0f);  // the unused position is kept
}

TEST(Obj, SharedCornersShareAVertex) {
  auto f = parse("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.vertex_count(), 4u);
  EXPECT_EQ(f->mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(f->polygons_triangulated, 1u);
}

TEST(Obj, OnePositionWithTwoUvsBecomesTwoVertices) {
  auto f = parse("v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 0.5 0.5\nf 1/1 2/1 3/1\nf 1/2 3/2 2/2\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.vertex_count(), 6u);
}

TEST(Obj, VertexColours) {
  auto f = parse("v 0 0 0 1 0 0\nv 1 0 0 0 1 0\nv 0 1 0 0 0 1\nf 1 2 3\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  ASSERT_EQ(f->mesh.color_channels, 3);
  EXPECT_EQ(f->mesh.colors, (std::vector<uint8_t>{255, 0, 0, 0, 255, 0, 0, 0, 255}));
}

TEST(Obj, Errors) {
  struct Case {
    const char* text;
    const char* fragment;
  } cases[] = {
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 4\n", "line 4: position index 4 out of range (3 defined)"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 -4\n", "position index -4 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1/5 2 3\n", "texture coordinate index 5 out of range"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 0\n", "bad face index"},
      {"v 0 0\n", "line 1: 'v' needs three coordinates"},
      {"v 0 nan 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n", "non-finite"},
      {"v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 x\n", "bad face"},
      {"v 0 0 0\n", "no faces"},
      {"", "no faces"},
      {"v 0 0 0\nv 1 0 0\nf 1 2\n", "no faces (1 with fewer than three corners skipped)"},
  };
  for (const auto& c : cases) {
    auto f = parse(c.text);
    ASSERT_FALSE(f.ok()) << c.text;
    EXPECT_NE(f.status().message().find(c.fragment), std::string::npos) << f.status().message();
    EXPECT_EQ(f.status().message().rfind("t.obj", 0), 0u);
  }
}

TEST(Obj, WriterRoundTrip) {
  Mesh m = test::cube_with_attributes();
  m.color_channels = 0;  // OBJ colours carry 3 channels only
  m.colors.clear();
  std::string text = write_obj(m);
  auto f = read_obj(text.data(), text.size(), "rt.obj");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.positions, m.positions);
  EXPECT_EQ(f->mesh.triangles, m.triangles);
  EXPECT_EQ(f->mesh.uvs, m.uvs);
  EXPECT_EQ(f->mesh.normals, m.normals);
}

TEST(Obj, WriterRoundTripWithColours) {
  Mesh m = test::cube();
  m.color_channels = 3;
  for (int i = 0; i < 24; ++i) m.colors.push_back(static_cast<uint8_t>(i * 11));
  std::string text = write_obj(m);
  auto f = read_obj(text.data(), text.size(), "rt.obj");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.colors, m.colors);
}

}  // namespace
}  // namespace ultron
