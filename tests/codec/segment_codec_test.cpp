// Round trips of the segment codec: exact on the grid, every attribute kind,
// the Draco hazards (reordering, coincident vertices, degenerate faces,
// non-manifold edges, unreferenced vertices).
#include <gtest/gtest.h>

#include <algorithm>
#include <array>
#include <cmath>

#include "draco_key_frame.h"
#include "mesh/test_meshes.h"
#include "segment_format.h"
#include "ultron/codec.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

using test::pointers;

codec::SegmentGrid grid_of(const EncodedSegment& e) {
  codec::SegmentHeader h;
  codec::SegmentSections s;
  EXPECT_TRUE(codec::parse_segment(e.payload.data(), e.payload.size(), &h, &s).ok());
  return h.grid;
}

// Frames 1..: every decoded coordinate is the grid value the encoder chose
// for its source vertex. Frame 0 is Draco's quantization of the same value
// (it may round the other way at a cell boundary).
void expect_exact_on_grid(const std::vector<Mesh>& input, const EncodedSegment& e, const std::vector<Mesh>& decoded) {
  const codec::SegmentGrid g = grid_of(e);
  ASSERT_EQ(decoded.size(), input.size());
  for (size_t f = 0; f < input.size(); ++f) {
    const Mesh& d = decoded[f];
    ASSERT_EQ(d.vertex_count(), e.source_vertex.size());
    for (size_t p = 0; p < d.vertex_count(); ++p) {
      const uint32_t src = e.source_vertex[p];
      for (int c = 0; c < 3; ++c) {
        const float want = input[f].positions[3 * src + c];
        const float got = d.positions[3 * p + c];
        if (f > 0) {
          ASSERT_EQ(got, g.dequantize(g.quantize(want, c), c)) << "frame " << f << " point " << p;
        } else {
          ASSERT_LE(std::fabs(double(got) - want), 0.5001 * g.delta()) << "key frame point " << p;
        }
      }
    }
  }
}

std::vector<Mesh> sample_frames(SampleKind kind, size_t count, double detail = 0.25) {
  SampleOptions o;
  o.kind = kind;
  o.detail = detail;
  std::vector<Mesh> frames;
  for (size_t i = 0; i < count; ++i) frames.push_back(make_sample_frame(o, i));
  return frames;
}

TEST(SegmentCodec, SampleRoundTripIsExactOnTheGrid) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 12);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->stats.frames, 12u);
  EXPECT_EQ(e->stats.key_vertices, frames[0].vertex_count());
  EXPECT_GT(e->stats.position_bytes, 0u);
  auto d = decode_segment(e->payload.data(), e->payload.size(), 12);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  // The decoded triangles are the input's, through the point map.
  for (const Mesh& m : *d) EXPECT_EQ(m.triangles, (*d)[0].triangles);
  std::vector<std::array<uint32_t, 3>> want, got;
  for (size_t t = 0; t < frames[0].triangle_count(); ++t) {
    std::array<uint32_t, 3> a{frames[0].triangles[3 * t], frames[0].triangles[3 * t + 1], frames[0].triangles[3 * t + 2]};
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    want.push_back(a);
  }
  for (size_t t = 0; t < (*d)[0].triangle_count(); ++t) {
    std::array<uint32_t, 3> a;
    for (int k = 0; k < 3; ++k) a[k] = e->source_vertex[(*d)[0].triangles[3 * t + k]];
    std::rotate(a.begin(), std::min_element(a.begin(), a.end()), a.end());
    got.push_back(a);
  }
  std::sort(want.begin(), want.end());
  std::sort(got.begin(), got.end());
  EXPECT_EQ(want, got);
}

// From 1024 vertices the predictor prepares each frame's share on a second
// thread (position_predictor.cpp), below that in place: both must give what
// the encoder computed, and a second encode the same bytes.
TEST(SegmentCodec, RoundTripIsExactAndDeterministicBelowAndAboveTheThreadedSize) {
  for (const auto& [detail, large] : {std::pair{0.1, false}, std::pair{0.5, true}}) {
    std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 8, detail);
    ASSERT_EQ(frames[0].vertex_count() >= 1024, large) << frames[0].vertex_count();
    auto e = encode_segment(pointers(frames), CodecOptions{});
    ASSERT_TRUE(e.ok()) << e.status().message();
    auto again = encode_segment(pointers(frames), CodecOptions{});
    ASSERT_TRUE(again.ok()) << again.status().message();
    EXPECT_EQ(e->payload, again->payload);
    auto d = decode_segment(e->payload.data(), e->payload.size(), 8);
    ASSERT_TRUE(d.ok()) << d.status().message();
    expect_exact_on_grid(frames, *e, *d);
  }
}

// The predictor's arithmetic is part of the format (format-spec/codec.md):
// a round trip cannot see a change that the encoder and decoder share, so
// the bytes of two sample segments (one prepared in place, one on the
// second thread) are pinned here. They change only with a new codec
// version, together with the spec.
TEST(SegmentCodec, PayloadBytesArePinned) {
  auto fnv1a = [](const std::vector<uint8_t>& bytes) {
    uint64_t h = 14695981039346656037ull;
    for (uint8_t b : bytes) h = (h ^ b) * 1099511628211ull;
    return h;
  };
  const struct {
    double detail;
    size_t bytes;
    uint64_t hash;
  } pinned[] = {{0.1, 5733, 13585666496677028661ull}, {0.5, 16156, 5249804050486460882ull}};
  for (const auto& p : pinned) {
    std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 8, p.detail);
    auto e = encode_segment(pointers(frames), CodecOptions{});
    ASSERT_TRUE(e.ok()) << e.status().message();
    EXPECT_EQ(e->payload.size(), p.bytes) << "detail " << p.detail;
    EXPECT_EQ(fnv1a(e->payload), p.hash) << "detail " << p.detail;
  }
}

TEST(SegmentCodec, FinerQpGivesSmallerErrorAndMoreBytes) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 6);
  CodecOptions coarse, fine;
  coarse.position_bits = 8;
  fine.position_bits = 12;
  auto a = encode_segment(pointers(frames), coarse), b = encode_segment(pointers(frames), fine);
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_LT(a->payload.size(), b->payload.size());
  EXPECT_NEAR(a->stats.grid_step / b->stats.grid_step, 4095.0 / 255.0, 0.01);
}

TEST(SegmentCodec, GridStepIsTheFinestPerFrameDracoStep) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 8);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok());
  double finest = 1e30;
  for (const Mesh& m : frames) finest = std::min(finest, compute_bounds(m).max_extent() / 1023.0);
  EXPECT_LE(e->stats.grid_step, finest * (1 + 1e-6));
  EXPECT_GE(e->stats.grid_step, finest * (1 - 1e-4));
  CodecOptions box;
  box.grid = GridMode::kSegmentBox;
  auto b = encode_segment(pointers(frames), box);
  ASSERT_TRUE(b.ok());
  EXPECT_GE(b->stats.grid_step, e->stats.grid_step);
}

// Draco takes origin and range as six-decimal text: a model too small for
// that, even with the 22 bits a segment may have, is refused as such at
// every scale, never as "too large" or told to lower --qp.
TEST(SegmentCodec, ATinyModelIsRefusedAsTooSmall) {
  for (float scale : {1e-9f, 1e-10f, 1e-12f, 1e-15f, 1e-30f}) {
    Mesh m = sample_frames(SampleKind::kConstant, 1)[0];
    for (float& x : m.positions) x *= scale;
    std::vector<const Mesh*> one{&m};
    auto e = encode_segment(one, CodecOptions{});
    ASSERT_FALSE(e.ok()) << scale;
    EXPECT_NE(e.status().message().find("coordinates span less than Draco's six-decimal options"), std::string::npos)
        << scale << ": " << e.status().message();
  }
}

// A model of a few hundred-thousandths, whose range six decimals round by
// more than 1% of a step, takes more bits of the same step (QA: refused or
// not by where its range fell, a coarser --qp refused where a finer passed).
// Past the bits a segment may have (22) it is refused as too small, not
// told to lower a --qp that is not the cause.
TEST(SegmentCodec, ATinyModelTakesMoreBitsOfTheStepItAskedFor) {
  for (float scale : {1e-5f, 1.3e-5f, 3e-5f}) {
    for (int qp : {4, 6, 10, 20}) {
      Mesh m = sample_frames(SampleKind::kConstant, 1, 0.2)[0];
      for (float& x : m.positions) x *= scale;
      std::vector<const Mesh*> one{&m};
      CodecOptions o;
      o.position_bits = qp;
      o.grid = GridMode::kSegmentBox;
      auto e = encode_segment(one, o);
      if (qp == 20) {
        if (!e.ok()) {
          EXPECT_NE(e.status().message().find("scale the model up"), std::string::npos) << e.status().message();
        }
        continue;
      }
      ASSERT_TRUE(e.ok()) << scale << " qp " << qp << ": " << e.status().message();
      const Bounds b = compute_bounds(m);
      const double extent = std::max({b.max[0] - b.min[0], b.max[1] - b.min[1], b.max[2] - b.min[2]});
      EXPECT_NEAR(e->stats.grid_step, extent / ((1 << qp) - 1), 0.011 * extent / ((1 << qp) - 1)) << scale << " qp " << qp;
      auto d = decode_segment(e->payload.data(), e->payload.size(), 1);
      ASSERT_TRUE(d.ok()) << d.status().message();
      expect_exact_on_grid({m}, *e, *d);
    }
  }
}

// QA: a model spanning 2e38 was told to scale up.
TEST(SegmentCodec, AHugeModelIsRefusedAsTooLarge) {
  Mesh m;
  m.positions = {1e38f, 1e38f, 1e38f, -1e38f, -1e38f, -1e38f, 1e38f, -1e38f, 1e38f};
  m.triangles = {0, 1, 2};
  // A live segment's grid takes in a margin around its key: 3e38, past float.
  const Status s = check_key_frame(m, CodecOptions{});
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.message().find("scale the model up"), std::string::npos) << s.message();
  EXPECT_NE(s.message().find("scale the model down"), std::string::npos) << s.message();
}

TEST(SegmentCodec, OneFrameSegment) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kVarying, 1, 0.2);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->stats.position_bytes, 0u);
  auto d = decode_segment(e->payload.data(), e->payload.size(), 1);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  // Decoded without a coding order: the same key frame as the first of a
  // longer segment, which takes the traversal.
  std::vector<Mesh> twice = {frames[0], frames[0]};
  auto e2 = encode_segment(pointers(twice), CodecOptions{});
  ASSERT_TRUE(e2.ok()) << e2.status().message();
  auto d2 = decode_segment(e2->payload.data(), e2->payload.size(), 2);
  ASSERT_TRUE(d2.ok()) << d2.status().message();
  EXPECT_EQ((*d)[0].positions, (*d2)[0].positions);
  EXPECT_EQ((*d)[0].triangles, (*d2)[0].triangles);
}

TEST(SegmentCodec, DeterministicBytes) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 5);
  auto a = encode_segment(pointers(frames), CodecOptions{}), b = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->payload, b->payload);
}

// A strip of quads whose middle column is duplicated: the left faces use one
// copy, the right faces the other. In the key frame the copies coincide; later
// they move apart (a cut opening up) and must be followed separately.
std::vector<Mesh> opening_seam(int frames) {
  std::vector<Mesh> out;
  for (int f = 0; f < frames; ++f) {
    Mesh m;
    const float open = 0.01f * f;
    for (int y = 0; y <= 4; ++y) {
      for (int x = 0; x <= 4; ++x) m.positions.insert(m.positions.end(), {x * 0.25f - (x == 2 ? open : 0), y * 0.25f, 0.1f * f});
    }
    for (int y = 0; y <= 4; ++y) m.positions.insert(m.positions.end(), {0.5f + open, y * 0.25f, 0.1f * f});  // copies of column 2
    auto v = [](int x, int y) { return static_cast<uint32_t>(y * 5 + x); };
    auto right = [&](int x, int y) { return x == 2 ? static_cast<uint32_t>(25 + y) : v(x, y); };
    for (int y = 0; y < 4; ++y) {
      for (int x = 0; x < 4; ++x) {
        auto id = [&](int xx, int yy) { return x >= 2 ? right(xx, yy) : v(xx, yy); };
        m.triangles.insert(m.triangles.end(), {id(x, y), id(x + 1, y), id(x + 1, y + 1), id(x, y), id(x + 1, y + 1), id(x, y + 1)});
      }
    }
    out.push_back(std::move(m));
  }
  return out;
}

TEST(SegmentCodec, CoincidentKeyVerticesStayDistinctWhenTheyMoveApart) {
  std::vector<Mesh> frames = opening_seam(6);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->stats.key_vertices, 30u);
  auto d = decode_segment(e->payload.data(), e->payload.size(), 6);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  // In the last frame the two copies are 0.1 apart in the output too.
  std::vector<uint32_t> copy_a, copy_b;
  for (size_t p = 0; p < e->source_vertex.size(); ++p) {
    if (e->source_vertex[p] == 2) copy_a.push_back(static_cast<uint32_t>(p));
    if (e->source_vertex[p] == 25) copy_b.push_back(static_cast<uint32_t>(p));
  }
  ASSERT_EQ(copy_a.size(), 1u);
  ASSERT_EQ(copy_b.size(), 1u);
  EXPECT_NEAR(d->back().positions[3 * copy_b[0]] - d->back().positions[3 * copy_a[0]], 0.1, 0.01);
}

// QA: two vertices on no face, far from the surface, made the grid cover
// them (each triangle's error 8 times larger), and a frame where they moved
// further would have left the grid. They are not coded: the grid is the
// surface's, and they may go anywhere.
TEST(SegmentCodec, VerticesOnNoFaceNeitherWidenTheGridNorLeaveIt) {
  std::vector<Mesh> plain, stray;
  for (int t = 0; t < 3; ++t) {
    Mesh m = test::grid(6, 6);
    for (size_t i = 0; i < m.vertex_count(); ++i) m.positions[3 * i + 2] = 0.02f * t * m.positions[3 * i];
    plain.push_back(m);
    const float far = t == 2 ? 1e6f : 50.f;
    m.positions.insert(m.positions.end(), {far, far, far, -far, 2, 1});
    stray.push_back(std::move(m));
  }
  auto key_plain = SegmentEncoder::start(plain[0], CodecOptions{});
  auto key_stray = SegmentEncoder::start(stray[0], CodecOptions{});
  ASSERT_TRUE(key_plain.ok() && key_stray.ok());
  for (int t = 1; t < 3; ++t) {
    ASSERT_TRUE((*key_plain)->add(plain[t]).ok());
    ASSERT_TRUE((*key_stray)->accepts(stray[t]).ok()) << (*key_stray)->accepts(stray[t]).message();
    ASSERT_TRUE((*key_stray)->add(stray[t]).ok());
  }
  auto a = (*key_plain)->finish(), b = (*key_stray)->finish();
  ASSERT_TRUE(a.ok() && b.ok());
  EXPECT_EQ(a->payload, b->payload) << "the same surface, the same bytes";
  Mesh nan_stray = stray[1];
  nan_stray.positions.back() = NAN;
  auto again = SegmentEncoder::start(stray[0], CodecOptions{});
  ASSERT_TRUE(again.ok());
  EXPECT_FALSE((*again)->accepts(nan_stray).ok()) << "a NaN is refused wherever it is";
}

TEST(SegmentCodec, DegenerateDuplicateAndNonManifoldFacesAndUnusedVertices) {
  std::vector<Mesh> frames;
  for (int f = 0; f < 4; ++f) {
    Mesh m = test::grid(4, 4);
    const uint32_t base = static_cast<uint32_t>(m.vertex_count());
    // A fin on edge (0,1): three faces share that edge (non-manifold).
    m.positions.insert(m.positions.end(), {0.1f, 0.0f, 0.3f});
    m.triangles.insert(m.triangles.end(), {0, 1, base});
    m.triangles.insert(m.triangles.end(), {6, 6, 7});     // repeats a vertex: always degenerate
    m.triangles.insert(m.triangles.end(), {0, 1, 2});     // collinear corners: zero area
    m.triangles.insert(m.triangles.end(), {5, 6, 11});    // a duplicate face
    m.positions.insert(m.positions.end(), {9.f, 9.f, 9.f});  // used by no face
    for (size_t i = 0; i < m.positions.size(); i += 3) m.positions[i + 2] += 0.05f * f * m.positions[i];
    frames.push_back(std::move(m));
  }
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  auto d = decode_segment(e->payload.data(), e->payload.size(), 4);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  // Only the face that repeats a vertex is dropped; nothing maps to the unused vertex.
  EXPECT_EQ((*d)[0].triangle_count(), frames[0].triangle_count() - 1);
  const uint32_t unused = static_cast<uint32_t>(frames[0].vertex_count() - 1);
  EXPECT_EQ(std::count(e->source_vertex.begin(), e->source_vertex.end(), unused), 0);
}

// Which of Draco's decoded face lists are the key frame's faces: the same
// faces in any order and rotation, and a fin (two faces on the same three
// vertices wound both ways) wound alike, but no other face turned.
TEST(KeyFrameFaces, OnlyAFinWoundBothWaysMayComeBackWoundAlike) {
  auto same = [](const std::vector<uint32_t>& want, const std::vector<uint32_t>& got) {
    return codec::same_faces_but_fin_windings(want, got);
  };
  const std::vector<uint32_t> sheet = {0, 1, 2, 1, 3, 2};
  EXPECT_TRUE(same(sheet, {3, 2, 1, 2, 0, 1}));
  EXPECT_FALSE(same(sheet, {0, 2, 1, 1, 3, 2})) << "a face turned";
  EXPECT_FALSE(same(sheet, {0, 1, 2, 1, 3, 0})) << "another face";
  const std::vector<uint32_t> fin = {0, 1, 2, 1, 3, 2, 1, 2, 4, 2, 1, 4};
  EXPECT_TRUE(same(fin, {0, 1, 2, 1, 3, 2, 1, 2, 4, 1, 2, 4}));
  EXPECT_TRUE(same(fin, {0, 1, 2, 1, 3, 2, 4, 2, 1, 2, 1, 4}));
  EXPECT_FALSE(same(fin, {0, 2, 1, 1, 3, 2, 1, 2, 4, 1, 2, 4})) << "the fin wound alike and a face turned";
  EXPECT_FALSE(same(fin, {0, 1, 2, 1, 3, 2, 1, 2, 4})) << "a face missing";
  const std::vector<uint32_t> twice = {0, 1, 2, 0, 1, 2};  // a face twice, not a fin
  EXPECT_FALSE(same(twice, {0, 2, 1, 0, 2, 1}));
  EXPECT_FALSE(same(twice, {0, 1, 2, 0, 2, 1}));
}

// A wavy grid with per-frame normals and colours and constant UVs.
std::vector<Mesh> attributed_frames(int count, bool vary_normals, bool vary_colors) {
  std::vector<Mesh> frames;
  for (int f = 0; f < count; ++f) {
    Mesh m = test::grid(8, 8);
    const size_t n = m.vertex_count();
    for (size_t i = 0; i < n; ++i) {
      const float x = m.positions[3 * i], y = m.positions[3 * i + 1];
      m.positions[3 * i + 2] = 0.1f * std::sin(6 * x + 0.3f * f) * std::cos(4 * y);
      const float phase = vary_normals ? 0.2f * f : 0;
      const float nx = 0.3f * std::sin(3 * x + phase), ny = 0.3f * std::cos(2 * y), nz = 1.0f;
      const float len = std::sqrt(nx * nx + ny * ny + nz * nz);
      m.normals.insert(m.normals.end(), {nx / len, ny / len, nz / len});
      m.uvs.insert(m.uvs.end(), {x, 1 - y});
      const int shift = vary_colors ? 5 * f : 0;
      m.colors.insert(m.colors.end(), {static_cast<uint8_t>(255 * x), static_cast<uint8_t>((int(200 * y) + shift) % 256),
                                       static_cast<uint8_t>(40 + (i % 7) * 30)});
    }
    m.color_channels = 3;
    frames.push_back(std::move(m));
  }
  return frames;
}

void expect_attributes(const std::vector<Mesh>& input, const EncodedSegment& e, const std::vector<Mesh>& decoded,
                       int normal_bits, bool exact_normals) {
  const double normal_step = 2.0 / ((1 << normal_bits) - 1);
  for (size_t f = 0; f < input.size(); ++f) {
    const Mesh& d = decoded[f];
    ASSERT_EQ(d.normals.size(), 3 * d.vertex_count());
    ASSERT_EQ(d.uvs.size(), 2 * d.vertex_count());
    ASSERT_EQ(d.color_channels, 3);
    for (size_t p = 0; p < d.vertex_count(); ++p) {
      const uint32_t s = e.source_vertex[p];
      for (int c = 0; c < 3; ++c) {
        EXPECT_EQ(d.colors[3 * p + c], input[f].colors[3 * s + c]) << "frame " << f;
        const double err = std::fabs(d.normals[3 * p + c] - input[f].normals[3 * s + c]);
        // Per-frame normals are on a uniform grid of qn bits per component;
        // Draco's key normals are octahedral, a little coarser.
        EXPECT_LE(err, exact_normals ? 0.5 * normal_step + 1e-6 : 4 * normal_step) << "frame " << f;
      }
      for (int c = 0; c < 2; ++c) EXPECT_NEAR(d.uvs[2 * p + c], input[f].uvs[2 * s + c], 1.0 / 2047 + 1e-6);
    }
  }
}

TEST(SegmentCodec, PerFrameNormalsAndColoursAreCodedEveryFrame) {
  std::vector<Mesh> frames = attributed_frames(5, true, true);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_GT(e->stats.attribute_bytes, 0u);
  auto d = decode_segment(e->payload.data(), e->payload.size(), 5);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  expect_attributes(frames, *e, *d, 8, true);
}

TEST(SegmentCodec, ConstantAttributesAreCodedOnce) {
  std::vector<Mesh> frames = attributed_frames(5, false, false);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok()) << e.status().message();
  // Frame 0's normals and colours only: what a one-frame segment of the key holds.
  std::vector<Mesh> key_only(frames.begin(), frames.begin() + 1);
  auto one = encode_segment(pointers(key_only), CodecOptions{});
  ASSERT_TRUE(one.ok());
  EXPECT_EQ(e->stats.attribute_bytes, one->stats.attribute_bytes);
  auto d1 = decode_segment(one->payload.data(), one->payload.size(), 1);
  ASSERT_TRUE(d1.ok()) << d1.status().message();
  expect_exact_on_grid(key_only, *one, *d1);
  expect_attributes(key_only, *one, *d1, 8, true);
  auto varying = encode_segment(pointers(attributed_frames(5, true, true)), CodecOptions{});
  ASSERT_TRUE(varying.ok());
  EXPECT_GT(varying->stats.attribute_bytes, e->stats.attribute_bytes);
  auto d = decode_segment(e->payload.data(), e->payload.size(), 5);
  ASSERT_TRUE(d.ok()) << d.status().message();
  expect_exact_on_grid(frames, *e, *d);
  expect_attributes(frames, *e, *d, 8, true);
}

TEST(SegmentCodec, RejectsFramesThatDoNotShareTheKeyFrame) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kVarying, 2, 0.2);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("connectivity"), std::string::npos);
  std::vector<Mesh> uv = attributed_frames(2, false, false);
  uv[1].uvs[0] += 0.5f;
  EXPECT_FALSE(encode_segment(pointers(uv), CodecOptions{}).ok());
}

TEST(SegmentCodec, ExtractedKeyFrameIsPlainDraco) {
  std::vector<Mesh> frames = sample_frames(SampleKind::kConstant, 3);
  auto e = encode_segment(pointers(frames), CodecOptions{});
  ASSERT_TRUE(e.ok());
  auto key = extract_key_frame(e->payload.data(), e->payload.size());
  ASSERT_TRUE(key.ok());
  EXPECT_EQ(key->size(), e->stats.key_bytes);
  EXPECT_EQ(std::string(key->begin(), key->begin() + 5), "DRACO");
}

TEST(SegmentCodec, CodecConfigRoundTrip) {
  CodecOptions o;
  o.position_bits = 12;
  o.grid = GridMode::kSegmentBox;
  std::vector<uint8_t> b = encode_codec_config(o);
  auto back = decode_codec_config(b.data(), b.size());
  ASSERT_TRUE(back.ok());
  EXPECT_EQ(back->position_bits, 12);
  EXPECT_EQ(back->grid, GridMode::kSegmentBox);
  b.push_back(0);
  EXPECT_FALSE(decode_codec_config(b.data(), b.size()).ok());
}

}  // namespace
}  // namespace ultron
