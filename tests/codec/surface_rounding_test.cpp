// Frames coded as PositionCoding::kOnSurface (tracked frames) take, per
// coordinate, a grid value within one step where it saves bits, weighing
// the distance it adds along the surface's normal; exact frames and a zero
// lambda code every coordinate on its own cell.
#include <gtest/gtest.h>

#include <algorithm>
#include <cmath>
#include <random>

#include "surface_rounding.h"
#include "ultron/codec.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

// The sample with a little noise on every vertex, as a tracked frame's
// surface fit leaves: what makes the exact residuals expensive.
std::vector<Mesh> noisy_frames(size_t count) {
  SampleOptions o;
  o.kind = SampleKind::kConstant;
  o.detail = 0.25;
  std::mt19937 rng(7);
  std::normal_distribution<float> noise(0.f, 1.f);
  std::vector<Mesh> frames;
  for (size_t f = 0; f < count; ++f) {
    Mesh m = make_sample_frame(o, f);
    const double step = compute_bounds(m).max_extent() / 1023.0;
    if (f > 0)
      for (float& x : m.positions) x += static_cast<float>(0.4 * step) * noise(rng);
    frames.push_back(std::move(m));
  }
  return frames;
}

struct Coded {
  EncodedSegment segment;
  std::vector<Mesh> decoded;
};

Coded code(const std::vector<Mesh>& frames, PositionCoding coding, double lambda) {
  CodecOptions o;
  o.surface_lambda = lambda;
  std::vector<const Mesh*> all;
  for (const Mesh& m : frames) all.push_back(&m);
  auto e = encode_segment(all, o, std::vector<PositionCoding>(frames.size(), coding));
  EXPECT_TRUE(e.ok()) << e.status().message();
  auto d = decode_segment(e->payload.data(), e->payload.size(), static_cast<uint32_t>(frames.size()));
  EXPECT_TRUE(d.ok()) << d.status().message();
  return {std::move(*e), std::move(*d)};
}

// Area-weighted vertex normals of the input frame, computed here on their
// own so that the test does not take the encoder's word for them.
std::vector<double> normals_of(const Mesh& m) {
  std::vector<double> n(m.positions.size(), 0.0);
  for (size_t t = 0; t < m.triangles.size(); t += 3) {
    const float* p[3];
    for (int k = 0; k < 3; ++k) p[k] = &m.positions[3 * size_t(m.triangles[t + k])];
    const double u[3] = {p[1][0] - p[0][0], p[1][1] - p[0][1], p[1][2] - p[0][2]};
    const double w[3] = {p[2][0] - p[0][0], p[2][1] - p[0][1], p[2][2] - p[0][2]};
    const double x[3] = {u[1] * w[2] - u[2] * w[1], u[2] * w[0] - u[0] * w[2], u[0] * w[1] - u[1] * w[0]};
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) n[3 * size_t(m.triangles[t + k]) + c] += x[c];
  }
  for (size_t v = 0; v < n.size(); v += 3) {
    const double l = std::sqrt(n[v] * n[v] + n[v + 1] * n[v + 1] + n[v + 2] * n[v + 2]);
    for (int c = 0; c < 3; ++c) n[v + c] = l > 0 ? n[v + c] / l : 0;
  }
  return n;
}

struct Errors {
  double max_coordinate = 0;  // grid steps
  double normal_rms = 0;      // grid steps, along the input's vertex normals
};

Errors errors_of(const std::vector<Mesh>& frames, const Coded& c) {
  Errors e;
  double sum = 0;
  size_t count = 0;
  for (size_t f = 1; f < frames.size(); ++f) {
    const std::vector<double> n = normals_of(frames[f]);
    for (size_t p = 0; p < c.decoded[f].vertex_count(); ++p) {
      const size_t v = 3 * size_t(c.segment.source_vertex[p]);
      double along = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = (double(c.decoded[f].positions[3 * p + k]) - frames[f].positions[v + k]) / c.segment.stats.grid_step;
        e.max_coordinate = std::max(e.max_coordinate, std::fabs(d));
        along += d * n[v + k];
      }
      sum += along * along;
      ++count;
    }
  }
  e.normal_rms = std::sqrt(sum / double(count));
  return e;
}

TEST(SurfaceRounding, SavesBytesWithinAStepAndNoFartherAcrossTheSurface) {
  const std::vector<Mesh> frames = noisy_frames(6);
  const Coded exact = code(frames, PositionCoding::kExact, CodecOptions{}.surface_lambda);
  const Coded surface = code(frames, PositionCoding::kOnSurface, CodecOptions{}.surface_lambda);
  const Errors ee = errors_of(frames, exact), es = errors_of(frames, surface);
  EXPECT_LE(ee.max_coordinate, 0.5 + 1e-3);
  EXPECT_LE(es.max_coordinate, codec::kSurfaceReach + 1e-3);
  EXPECT_GT(es.max_coordinate, 0.5 + 1e-3) << "no coordinate left its own cell";
  // The default weighs distance along the normal highly enough to stay at
  // least as close across the surface as plain rounding, and still saves.
  EXPECT_LT(surface.segment.stats.position_bytes, 0.95 * exact.segment.stats.position_bytes);
  EXPECT_LE(es.normal_rms, ee.normal_rms);
}

TEST(SurfaceRounding, LambdaTradesBytesForDistanceAcrossTheSurface) {
  const std::vector<Mesh> frames = noisy_frames(6);
  const Coded cheap = code(frames, PositionCoding::kOnSurface, 1);
  const Coded middle = code(frames, PositionCoding::kOnSurface, 20);
  const Coded close = code(frames, PositionCoding::kOnSurface, 1e4);
  EXPECT_LT(cheap.segment.stats.position_bytes, middle.segment.stats.position_bytes);
  EXPECT_LT(middle.segment.stats.position_bytes, close.segment.stats.position_bytes);
  const Errors a = errors_of(frames, cheap), b = errors_of(frames, middle), c = errors_of(frames, close);
  EXPECT_GT(a.normal_rms, b.normal_rms);
  EXPECT_GT(b.normal_rms, c.normal_rms);
}

TEST(SurfaceRounding, ZeroLambdaAndExactFramesCodeEveryCoordinateOnItsCell) {
  const std::vector<Mesh> frames = noisy_frames(4);
  const Coded exact = code(frames, PositionCoding::kExact, 20);
  const Coded zero = code(frames, PositionCoding::kOnSurface, 0);
  EXPECT_EQ(exact.segment.payload, zero.segment.payload);
}

TEST(SurfaceRounding, VerticesAtOnePlaceStayTogether) {
  // A seam: every other triangle's first corner is a copy of its vertex (as
  // a mesh split for texture coordinates has). Rounding them apart, each on
  // its own prediction, would open a crack.
  std::vector<Mesh> frames = noisy_frames(5);
  std::vector<uint32_t> copy_of;
  const uint32_t n = static_cast<uint32_t>(frames[0].vertex_count());
  std::vector<uint32_t> copy(n, UINT32_MAX);
  for (size_t t = 0; t < frames[0].triangles.size(); t += 6) {
    const uint32_t v = frames[0].triangles[t];
    if (copy[v] == UINT32_MAX) copy[v] = n + static_cast<uint32_t>(copy_of.size()), copy_of.push_back(v);
  }
  for (Mesh& m : frames) {
    for (uint32_t v : copy_of)
      for (int c = 0; c < 3; ++c) m.positions.push_back(m.positions[3 * size_t(v) + c]);
    for (size_t t = 0; t < m.triangles.size(); t += 6) m.triangles[t] = copy[m.triangles[t]];
  }
  const Coded coded = code(frames, PositionCoding::kOnSurface, CodecOptions{}.surface_lambda);
  // Decoded points by source vertex (Draco may split one into several).
  for (size_t f = 1; f < frames.size(); ++f) {
    std::vector<const float*> at(frames[f].vertex_count(), nullptr);
    const Mesh& d = coded.decoded[f];
    for (size_t p = 0; p < d.vertex_count(); ++p) {
      const uint32_t src = coded.segment.source_vertex[p];
      if (at[src]) {
        EXPECT_TRUE(std::equal(at[src], at[src] + 3, &d.positions[3 * p])) << "split point of " << src;
      }
      at[src] = &d.positions[3 * p];
    }
    // (A vertex whose every triangle now uses its copy is on no face: Draco
    // drops it.)
    size_t pairs = 0;
    for (size_t k = 0; k < copy_of.size(); ++k) {
      const float *a = at[copy_of[k]], *b = at[n + k];
      if (!a || !b) continue;
      ++pairs;
      EXPECT_TRUE(std::equal(a, a + 3, b)) << "frame " << f << ": vertex " << copy_of[k] << " and its copy came apart";
    }
    EXPECT_GT(pairs, copy_of.size() / 2);
  }
}

TEST(SurfaceRounding, AVertexOnNoTriangleKeepsItsCell) {
  codec::SurfaceFrame s;
  s.position = {10.4, 20.6, 30.2};
  s.normal = {0, 0, 0};
  s.lambda = 1e-3;  // bits are all that count: only the missing normal keeps it
  s.max_value = 1023;
  const codec::ResidualModel model;
  double across = 0;
  EXPECT_EQ(codec::round_on_surface(s, 0, 0, 11, model, 0, 0, &across), 10);
  EXPECT_EQ(codec::round_on_surface(s, 0, 1, 20, model, 0, 0, &across), 21);
  EXPECT_EQ(across, 0.0);
}

TEST(SurfaceRounding, SlidesAlongTheSurfaceButNotAcrossIt) {
  // Normal along z: x is free to take the predicted value, z is not.
  codec::SurfaceFrame s;
  s.position = {10.4, 20.0, 30.4};
  s.normal = {0, 0, 1};
  s.lambda = 20;
  s.max_value = 1023;
  const codec::ResidualModel model;
  double across = 0;
  EXPECT_EQ(codec::round_on_surface(s, 0, 0, 11, model, 0, 0, &across), 11);
  EXPECT_EQ(codec::round_on_surface(s, 0, 1, 20, model, 0, 0, &across), 20);
  EXPECT_EQ(codec::round_on_surface(s, 0, 2, 31, model, 0, 0, &across), 30);
  EXPECT_NEAR(across, -0.4, 1e-12);
  // Never past kSurfaceReach, however cheap: the prediction 3 steps off is
  // not taken.
  across = 0;
  s.lambda = 1e-3;
  const int32_t x = codec::round_on_surface(s, 0, 0, 14, model, 0, 0, &across);
  EXPECT_LE(std::fabs(x - 10.4), codec::kSurfaceReach);
  // And never off the grid.
  s.position = {0.3, 1022.8, 5};
  across = 0;
  EXPECT_GE(codec::round_on_surface(s, 0, 0, -5, model, 0, 0, &across), 0);
  EXPECT_LE(codec::round_on_surface(s, 0, 1, 1030, model, 0, 0, &across), 1023);
}

}  // namespace
}  // namespace ultron
