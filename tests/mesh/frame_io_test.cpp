#include <gtest/gtest.h>

#include <fstream>

#include "mesh/test_meshes.h"
#include "ultron/frame_sink.h"
#include "ultron/frame_source.h"
#include "ultron/obj.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

TEST(FrameSource, NaturalSort) {
  std::vector<std::string> names = {"f10.ply", "f2.ply", "f1.ply", "f01.ply", "a.ply", "f100.ply"};
  std::sort(names.begin(), names.end(), natural_less);
  EXPECT_EQ(names, (std::vector<std::string>{"a.ply", "f1.ply", "f01.ply", "f2.ply", "f10.ply", "f100.ply"}));
}

TEST(FrameSource, DirectoryInNaturalOrderWithMixedFormats) {
  const std::string dir = test::temp_dir("dir_source");
  for (int i : {10, 2, 1}) {
    Mesh m = test::grid(i, 1);
    if (i == 2) ASSERT_TRUE(write_obj_file(dir + "/f" + std::to_string(i) + ".obj", m).ok());
    else ASSERT_TRUE(write_ply_file(dir + "/f" + std::to_string(i) + ".ply", m).ok());
  }
  std::ofstream(dir + "/notes.txt") << "not a mesh";
  auto src = open_frame_source({dir});
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->size_hint().value_or(0), 3u);
  std::vector<size_t> counts;
  for (;;) {
    auto f = (*src)->next();
    ASSERT_TRUE(f.ok()) << f.status().message();
    if (!*f) break;
    counts.push_back((*f)->mesh.triangle_count());
  }
  EXPECT_EQ(counts, (std::vector<size_t>{2, 4, 20}));
}

TEST(FrameSource, PatternStartsAtZeroOrOne) {
  const std::string dir = test::temp_dir("pattern_source");
  for (int i = 1; i <= 3; ++i) {
    char name[64];
    std::snprintf(name, sizeof name, "/frame_%03d.ply", i);
    ASSERT_TRUE(write_ply_file(dir + name, test::grid(i, 1)).ok());
  }
  auto src = open_frame_source({dir + "/frame_%03d.ply"});
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->size_hint().value_or(0), 3u);
  auto missing = open_frame_source({dir + "/nothing_%d.ply"});
  ASSERT_FALSE(missing.ok());
  EXPECT_NE(missing.status().message().find("no file matches"), std::string::npos);
}

TEST(FrameSource, ListOfFilesAndMissingFile) {
  const std::string dir = test::temp_dir("list_source");
  ASSERT_TRUE(write_ply_file(dir + "/b.ply", test::cube()).ok());
  ASSERT_TRUE(write_ply_file(dir + "/a.ply", test::grid(1, 1)).ok());
  auto src = open_frame_source({dir + "/b.ply", dir + "/a.ply"});
  ASSERT_TRUE(src.ok());
  auto first = (*src)->next();
  ASSERT_TRUE(first.ok() && *first);
  EXPECT_EQ((*first)->mesh.vertex_count(), 8u);  // given order, not sorted
  auto bad = open_frame_source({dir + "/b.ply", dir + "/missing.ply"});
  ASSERT_FALSE(bad.ok());
  EXPECT_NE(bad.status().message().find("missing.ply: no such file"), std::string::npos);
  // A directory, pattern or stdin is a whole input, not one frame of a list.
  for (const std::string& whole : {dir, dir + "/f_%d.ply", std::string("-")}) {
    auto mixed = open_frame_source({dir + "/b.ply", whole});
    ASSERT_FALSE(mixed.ok()) << whole;
    EXPECT_EQ(mixed.status().code(), ErrorCode::kInvalidArgument) << whole;
    EXPECT_NE(mixed.status().message().find("must be the only input"), std::string::npos) << mixed.status().message();
  }
}

TEST(FrameSource, PlyStreamSource) {
  std::vector<uint8_t> bytes = write_ply(test::cube());
  std::vector<uint8_t> second = write_ply(test::grid(2, 2));
  bytes.insert(bytes.end(), second.begin(), second.end());
  auto src = make_ply_stream_source(std::make_unique<MemoryByteSource>(bytes.data(), bytes.size(), "pipe", 5));
  size_t n = 0;
  for (;;) {
    auto f = src->next();
    ASSERT_TRUE(f.ok()) << f.status().message();
    if (!*f) break;
    ++n;
  }
  EXPECT_EQ(n, 2u);
}

TEST(FrameSink, DirectoryAndPatternAndObj) {
  const std::string dir = test::temp_dir("sink");
  auto sink = open_frame_sink(dir + "/out");
  ASSERT_TRUE(sink.ok()) << sink.status().message();
  ASSERT_TRUE((*sink)->write(7, test::cube(), 0.25).ok());
  auto back = read_ply_file(dir + "/out/frame_00007.ply");
  ASSERT_TRUE(back.ok()) << back.status().message();
  EXPECT_EQ(back->time_seconds.value_or(-1), 0.25);
  auto obj_sink = open_frame_sink(dir + "/m_%03d.obj");
  ASSERT_TRUE(obj_sink.ok());
  ASSERT_TRUE((*obj_sink)->write(3, test::cube(), std::nullopt).ok());
  EXPECT_TRUE(read_obj_file(dir + "/m_003.obj").ok());
  EXPECT_FALSE(open_frame_sink(dir + "/bad_%s.ply").ok());
  // Frame numbers are unsigned 64-bit (QA: a forged file's near 2^64 were
  // written as frame_-0030.ply).
  ASSERT_TRUE((*sink)->write(UINT64_MAX - 29, test::cube(), std::nullopt).ok());
  EXPECT_TRUE(read_ply_file(dir + "/out/frame_18446744073709551586.ply").ok());
}

// "%%" is a percent sign in a frame pattern (QA: refused as a second
// conversion); a width past 32 is refused rather than made into a name.
TEST(FramePattern, PercentSignsAndWidth) {
  const std::string dir = test::temp_dir("pattern_percent");
  auto sink = open_frame_sink(dir + "/f_%03d%%.ply");
  ASSERT_TRUE(sink.ok()) << sink.status().message();
  for (uint64_t i = 0; i < 2; ++i) ASSERT_TRUE((*sink)->write(i, test::cube(), std::nullopt).ok());
  ASSERT_TRUE(read_ply_file(dir + "/f_001%.ply").ok());
  auto src = open_frame_source({dir + "/f_%03d%%.ply"});
  ASSERT_TRUE(src.ok()) << src.status().message();
  EXPECT_EQ((*src)->size_hint().value_or(0), 2u);
  EXPECT_TRUE(open_frame_sink(dir + "/g_%0032d.ply").ok());
  for (const char* bad : {"/g_%33d.ply", "/g_%099999d.ply", "/g_%d%d.ply", "/g_%%.ply"}) {
    auto refused = open_frame_sink(dir + bad);
    ASSERT_FALSE(refused.ok()) << bad;
    EXPECT_EQ(refused.status().code(), ErrorCode::kInvalidArgument) << bad;
  }
  auto wide = open_frame_source({dir + "/f_%40d.ply"});
  ASSERT_FALSE(wide.ok());
  EXPECT_NE(wide.status().message().find("width is at most 32"), std::string::npos) << wide.status().message();
}

TEST(Mesh, ValidateNamesTheProblem) {
  Mesh m = test::cube();
  EXPECT_TRUE(validate_mesh(m).ok());
  m.triangles[5] = 8;
  EXPECT_NE(validate_mesh(m).message().find("index 8 out of range"), std::string::npos);
  m = test::cube();
  m.positions[4] = std::numeric_limits<float>::quiet_NaN();
  EXPECT_NE(validate_mesh(m).message().find("vertex 1"), std::string::npos);
  EXPECT_FALSE(validate_mesh(Mesh{}).ok());
}

TEST(Mesh, HasAreaUnlessEveryTriangleIsALineOrAPoint) {
  EXPECT_TRUE(has_area(test::cube()));
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 3, 0, 0, 0.1f, 0.2f, 0.3f};
  m.triangles = {0, 1, 2, 3, 3, 3, 0, 0, 1};  // collinear, one point, a repeated corner
  EXPECT_FALSE(has_area(m));
  // The same line far from the origin.
  m.positions = {1e6f, 1e6f, 1e6f, 1e6f + 1, 1e6f + 1, 1e6f + 1, 1e6f + 3, 1e6f + 3, 1e6f + 3, 0, 0, 0};
  EXPECT_FALSE(has_area(m));
  // A sliver has area: 1e-4 across a unit edge.
  m.positions = {0, 0, 0, 1, 0, 0, 0.5f, 1e-4f, 0, 0, 0, 0};
  EXPECT_TRUE(has_area(m));
}

// Triangles' boxes (grown by half the median edge) over the box of the
// bulk of the surface: on a flat grid any point is in 7-8 of them, whatever
// the resolution; triangles fanned out from the grid to one vertex above it
// put every point in a good share of all of them, and a stray triangle far
// off does not hide that.
TEST(Mesh, TriangleBoxOverlapCountsTheBoxesAPointIsIn) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  m.triangles = {0, 1, 2};
  EXPECT_DOUBLE_EQ(triangle_box_overlap(m), 1.0);  // one triangle: its box is the mesh's
  for (int w : {20, 60}) {
    const Mesh flat = test::grid(w, w);
    EXPECT_NEAR(triangle_box_overlap(flat), 7.5, 1.0) << w;
    Mesh fanned = flat;
    const uint32_t apex = static_cast<uint32_t>(fanned.vertex_count());
    fanned.positions.insert(fanned.positions.end(), {0.5f, 0.5f, 1.0f});
    for (size_t t = 0; t < flat.triangle_count(); t += 3)
      for (uint32_t c : {flat.triangles[3 * t], flat.triangles[3 * t + 1], apex}) fanned.triangles.push_back(c);
    EXPECT_GT(triangle_box_overlap(fanned), 0.02 * double(flat.triangle_count())) << w;
    const uint32_t far = static_cast<uint32_t>(fanned.vertex_count());
    fanned.positions.insert(fanned.positions.end(), {100, 100, 100, 150, 100, 100, 100, 150, 100});
    fanned.triangles.insert(fanned.triangles.end(), {far, far + 1, far + 2});
    EXPECT_GT(triangle_box_overlap(fanned), 0.02 * double(flat.triangle_count())) << w << ", a stray triangle far off";
  }
  EXPECT_EQ(triangle_box_overlap(Mesh{}), 0.0);
}

}  // namespace
}  // namespace ultron
