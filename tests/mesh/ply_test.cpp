#include <gtest/gtest.h>

#include <cstring>

#include "mesh/test_meshes.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

void expect_same_mesh(const Mesh& a, const Mesh& b) {
  EXPECT_EQ(a.positions, b.positions);
  EXPECT_EQ(a.triangles, b.triangles);
  EXPECT_EQ(a.normals, b.normals);
  EXPECT_EQ(a.uvs, b.uvs);
  EXPECT_EQ(a.colors, b.colors);
  EXPECT_EQ(a.color_channels, b.color_channels);
}

TEST(Ply, BinaryRoundTripKeepsEveryAttributeExactly) {
  Mesh m = test::cube_with_attributes();
  m.positions[0] = 0.1f;  // not exactly representable in decimal
  std::vector<uint8_t> bytes = write_ply(m);
  auto f = read_ply(bytes.data(), bytes.size(), "cube.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  expect_same_mesh(m, f->mesh);
}

TEST(Ply, AsciiRoundTripKeepsFloatsExactly) {
  Mesh m = test::cube_with_attributes();
  m.positions[0] = 0.1f;
  m.positions[5] = 1.0f / 3.0f;
  PlyWriteOptions o;
  o.format = PlyFormat::kAscii;
  o.time_seconds = 1.25;
  std::vector<uint8_t> bytes = write_ply(m, o);
  auto f = read_ply(bytes.data(), bytes.size(), "cube.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  expect_same_mesh(m, f->mesh);
  ASSERT_TRUE(f->time_seconds.has_value());
  EXPECT_DOUBLE_EQ(*f->time_seconds, 1.25);
}

// A time is a plain decimal, as the writer puts it: strtod read "0x10" as 16 s
// and " 1" past its space; anything else is no time (the frame gets --fps's).
TEST(Ply, CommentTimeIsAPlainDecimal) {
  const auto time_of = [](const std::string& comment) {
    const std::string ply = "ply\nformat ascii 1.0\ncomment time " + comment +
                            "\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                            "element face 1\nproperty list uchar int vertex_indices\nend_header\n"
                            "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n";
    auto f = read_ply(reinterpret_cast<const uint8_t*>(ply.data()), ply.size(), "t.ply");
    EXPECT_TRUE(f.ok()) << f.status().message();
    return f.ok() ? f->time_seconds : std::nullopt;
  };
  EXPECT_EQ(time_of("0.5").value_or(-1), 0.5);
  EXPECT_EQ(time_of("-2e-3").value_or(-1), -2e-3);
  for (const char* bad : {"0x10", "0x1p-4", "1.5s", "inf", "nan", "1e400", "+"})
    EXPECT_FALSE(time_of(bad).has_value()) << bad;
}

TEST(Ply, RgbWithoutAlphaHasThreeChannels) {
  Mesh m = test::cube();
  m.color_channels = 3;
  for (int i = 0; i < 24; ++i) m.colors.push_back(static_cast<uint8_t>(i * 10));
  std::vector<uint8_t> bytes = write_ply(m);
  auto f = read_ply(bytes.data(), bytes.size(), "c.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.color_channels, 3);
  EXPECT_EQ(f->mesh.colors, m.colors);
}

// Writes a value of the given PLY type, in either byte order.
template <typename T>
void put(std::string& out, T v, bool big_endian) {
  char b[sizeof(T)];
  std::memcpy(b, &v, sizeof(T));
  if (big_endian) std::reverse(b, b + sizeof(T));
  out.append(b, sizeof(T));
}

// A quad and a triangle, with every scalar type used somewhere.
std::string odd_types_ply(bool big_endian) {
  std::string s = "ply\nformat ";
  s += big_endian ? "binary_big_endian" : "binary_little_endian";
  s += " 1.0\ncomment odd types\nelement vertex 5\nproperty double x\nproperty float32 y\nproperty short z\n"
       "property uchar red\nproperty ushort green\nproperty float blue\nproperty int8 confidence\n"
       "property float s\nproperty float t\nelement face 2\nproperty uchar flags\n"
       "property list ushort int vertex_indices\nelement edge 1\nproperty int vertex1\nproperty uint vertex2\n"
       "end_header\n";
  for (int i = 0; i < 5; ++i) {
    put<double>(s, 0.5 * i, big_endian);
    put<float>(s, -1.0f * i, big_endian);
    put<int16_t>(s, static_cast<int16_t>(i - 2), big_endian);
    put<uint8_t>(s, static_cast<uint8_t>(50 * i), big_endian);
    put<uint16_t>(s, static_cast<uint16_t>(257 * 10 * i), big_endian);  // 16-bit colour: 10*i as a byte
    put<float>(s, 0.2f * i, big_endian);                                 // float colour in [0, 1]
    put<int8_t>(s, static_cast<int8_t>(-i), big_endian);
    put<float>(s, 0.25f * i, big_endian);
    put<float>(s, 1.0f - 0.25f * i, big_endian);
  }
  put<uint8_t>(s, 7, big_endian);
  put<uint16_t>(s, 4, big_endian);
  for (int v : {0, 1, 2, 3}) put<int32_t>(s, v, big_endian);
  put<uint8_t>(s, 0, big_endian);
  put<uint16_t>(s, 3, big_endian);
  for (int v : {1, 4, 2}) put<int32_t>(s, v, big_endian);
  put<int32_t>(s, 0, big_endian);
  put<uint32_t>(s, 1, big_endian);
  return s;
}

void check_odd_types(const Frame& f) {
  const Mesh& m = f.mesh;
  ASSERT_EQ(m.vertex_count(), 5u);
  EXPECT_EQ(m.positions[3 * 4 + 0], 2.0f);
  EXPECT_EQ(m.positions[3 * 4 + 1], -4.0f);
  EXPECT_EQ(m.positions[3 * 4 + 2], 2.0f);
  ASSERT_EQ(m.color_channels, 3);
  EXPECT_EQ(m.colors[3 * 2 + 0], 100);
  EXPECT_EQ(m.colors[3 * 2 + 1], 20);
  EXPECT_EQ(m.colors[3 * 2 + 2], 102);  // 0.4 * 255 rounded
  ASSERT_EQ(m.uvs.size(), 10u);
  EXPECT_EQ(m.uvs[2 * 3 + 0], 0.75f);
  EXPECT_EQ(m.uvs[2 * 3 + 1], 0.25f);
  // The quad is fan-split into two triangles; the edge element is skipped.
  EXPECT_EQ(m.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3, 1, 4, 2}));
  EXPECT_EQ(f.polygons_triangulated, 1u);
}

TEST(Ply, ReadsEveryScalarTypeLittleEndian) {
  std::vector<uint8_t> b = test::bytes_of(odd_types_ply(false));
  auto f = read_ply(b.data(), b.size(), "le.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  check_odd_types(*f);
}

TEST(Ply, ReadsEveryScalarTypeBigEndian) {
  std::vector<uint8_t> b = test::bytes_of(odd_types_ply(true));
  auto f = read_ply(b.data(), b.size(), "be.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  check_odd_types(*f);
}

TEST(Ply, AsciiWithAlternativeNamesAndPolygons) {
  const std::string text =
      "ply\r\nformat ascii 1.0\r\nobj_info made by hand\r\nelement vertex 6\r\nproperty float x\r\nproperty float y\r\n"
      "property float z\r\nproperty float nx\r\nproperty float ny\r\nproperty float nz\r\nproperty float texture_u\r\n"
      "property float texture_v\r\nproperty float quality\r\nelement face 2\r\n"
      "property list uchar uint vertex_index\r\nend_header\r\n"
      "0 0 0 0 0 1 0 0 9\n1 0 0 0 0 1 1 0 9\n1 1 0 0 0 1 1 1 9\n0 1 0 0 0 1 0 1 9\n2 0 0 0 0 1 0 0 9\n"
      "2   1 0   0 0 1 1 0 9\n5 0 1 2 3 4\n3 1 4 5\n";
  std::vector<uint8_t> b = test::bytes_of(text);
  auto f = read_ply(b.data(), b.size(), "a.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.triangle_count(), 4u);
  EXPECT_EQ(f->polygons_triangulated, 1u);
  EXPECT_EQ(f->mesh.normals.size(), 18u);
  EXPECT_EQ(f->mesh.uvs[2 * 2 + 1], 1.0f);
  EXPECT_FALSE(f->mesh.has_colors());
}

// Three vertices and these face lines.
Result<Frame> read_three_vertices_with_faces(int face_count, const std::string& faces) {
  std::vector<uint8_t> b = test::bytes_of(
      "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
      "element face " + std::to_string(face_count) + "\nproperty list uchar int vertex_indices\nend_header\n"
      "0 0 0\n1 0 0\n0 1 0\n" + faces);
  return read_ply(b.data(), b.size(), "s.ply");
}

TEST(Ply, SkipsFacesWithFewerThanThreeCornersAndCountsThem) {
  auto f = read_three_vertices_with_faces(3, "3 0 1 2\n2 0 1\n0\n");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.triangle_count(), 1u);
  EXPECT_EQ(f->faces_skipped, 2u);
}

TEST(Ply, AFileLeftWithoutTrianglesSaysHowManyFacesItSkipped) {
  auto f = read_three_vertices_with_faces(2, "2 0 1\n2 1 2\n");
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("PLY has no triangles (2 faces with fewer than three corners skipped)"),
            std::string::npos)
      << f.status().message();
}

// The format puts no order on elements: faces first index vertices still to
// come, against the header's count.
TEST(Ply, ReadsFacesBeforeVertices) {
  const std::string head =
      "ply\nformat ascii 1.0\nelement face 2\nproperty list uchar int vertex_indices\nelement vertex 4\n"
      "property float x\nproperty float y\nproperty float z\nend_header\n";
  std::vector<uint8_t> b = test::bytes_of(head + "3 0 1 2\n3 0 2 3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n");
  auto f = read_ply(b.data(), b.size(), "f.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  EXPECT_EQ(f->mesh.triangles, (std::vector<uint32_t>{0, 1, 2, 0, 2, 3}));
  EXPECT_EQ(f->mesh.vertex_count(), 4u);
  EXPECT_EQ(f->mesh.positions[3 * 2 + 1], 1.0f);
  b = test::bytes_of(head + "3 0 1 4\n3 0 2 3\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n");
  f = read_ply(b.data(), b.size(), "f.ply");
  ASSERT_FALSE(f.ok());
  EXPECT_NE(f.status().message().find("index 4 out of range (4 vertices)"), std::string::npos) << f.status().message();
}

// 1.0 is the only PLY version (also written 1 or 1.00); 2.0 is not this format.
TEST(Ply, ReadsVersionOneOnly) {
  auto with_version = [](const std::string& version) {
    return test::bytes_of("ply\nformat ascii " + version +
                          "\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\n"
                          "element face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n");
  };
  for (const char* ok : {"1.0", "1", "1.00"}) {
    std::vector<uint8_t> b = with_version(ok);
    auto f = read_ply(b.data(), b.size(), "v.ply");
    EXPECT_TRUE(f.ok()) << ok << ": " << f.status().message();
  }
  for (const char* bad : {"2.0", "1.1", "x", ""}) {
    std::vector<uint8_t> b = with_version(bad);
    auto f = read_ply(b.data(), b.size(), "v.ply");
    ASSERT_FALSE(f.ok()) << bad;
    EXPECT_NE(f.status().message().find("PLY format version"), std::string::npos) << f.status().message();
  }
}

TEST(Ply, FileRoundTrip) {
  const std::string dir = test::temp_dir("ply_file");
  Mesh m = test::cube_with_attributes();
  ASSERT_TRUE(write_ply_file(dir + "/c.ply", m).ok());
  auto f = read_ply_file(dir + "/c.ply");
  ASSERT_TRUE(f.ok()) << f.status().message();
  expect_same_mesh(m, f->mesh);
  EXPECT_EQ(f->name, dir + "/c.ply");
}

}  // namespace
}  // namespace ultron
