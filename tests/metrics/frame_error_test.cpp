// ultron eval's numbers must agree with direct computation on known cases.
#include <gtest/gtest.h>

#include <cmath>

#include "mesh/test_meshes.h"
#include "ultron/metrics.h"
#include "ultron/sample.h"

namespace ultron {
namespace {

TEST(FrameError, IdenticalMeshesHaveZeroErrorAndInfinitePsnr) {
  SampleOptions o;
  Mesh m = make_sample_frame(o, 3);
  auto e = measure_frame_error(m, m);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->mse, 0.0);
  EXPECT_EQ(e->hausdorff, 0.0);
  EXPECT_TRUE(std::isinf(e->psnr_db));
  EXPECT_EQ(capped_psnr(e->psnr_db), kPsnrCapDb);
  EXPECT_EQ(e->vertex_max.value_or(-1), 0.0);
}

TEST(FrameError, OffsetAlongTheNormalGivesThatDistance) {
  // Two parallel unit squares 0.01 apart: every sample of either is exactly
  // 0.01 from the other.
  Mesh a = test::square(0.f), b = test::square(0.01f);
  auto e = measure_frame_error(a, b);
  ASSERT_TRUE(e.ok()) << e.status().message();
  const double d = double(0.01f);
  EXPECT_NEAR(e->rms, d, 1e-9);
  EXPECT_NEAR(e->mean, d, 1e-9);
  EXPECT_NEAR(e->hausdorff, d, 1e-9);
  EXPECT_NEAR(e->peak, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(e->psnr_db, 10 * std::log10(2.0 / (d * d)), 1e-6);
  EXPECT_NEAR(e->vertex_max.value_or(0), d, 1e-9);
  EXPECT_NEAR(e->vertex_rms.value_or(0), d, 1e-9);
}

// QA: vertices on no face widened the bounding box, and with it the PSNR
// peak: the same RMS scored 17.6 dB higher. The peak is the surface's.
TEST(FrameError, VerticesOnNoFaceDoNotRaiseThePeak) {
  Mesh a = test::square(0.f), b = test::square(0.01f);
  Mesh stray = a;
  stray.positions.insert(stray.positions.end(), {5, 5, 5, -3, 2, 1});
  auto plain = measure_frame_error(a, b), with_stray = measure_frame_error(stray, b);
  ASSERT_TRUE(plain.ok() && with_stray.ok());
  EXPECT_NEAR(with_stray->peak, std::sqrt(2.0), 1e-12);
  EXPECT_NEAR(with_stray->psnr_db, plain->psnr_db, 1e-9);
  EXPECT_NEAR(with_stray->rms, plain->rms, 1e-12);
}

TEST(FrameError, RigidShiftOfAClosedSurfaceMatchesBruteForce) {
  // Brute force: distance from each sample to every triangle of the other
  // mesh, computed here without CGAL.
  Mesh a = make_sample_frame(SampleOptions{SampleKind::kConstant, 30, 0.05}, 0);
  Mesh b = a;
  for (size_t i = 0; i < b.positions.size(); i += 3) b.positions[i] += 0.02f;
  SamplingOptions so;
  so.min_area_samples = 200;
  so.samples_per_triangle = 0.5;
  auto e = measure_frame_error(a, b, so);
  ASSERT_TRUE(e.ok());

  auto point_triangle_d2 = [](const double p[3], const float* A, const float* B, const float* C) {
    // Closest point on a triangle (Ericson, Real-Time Collision Detection 5.1.5).
    double a[3], b[3], c[3];
    for (int k = 0; k < 3; ++k) a[k] = A[k], b[k] = B[k], c[k] = C[k];
    auto sub = [](const double* x, const double* y, double* o) { for (int k = 0; k < 3; ++k) o[k] = x[k] - y[k]; };
    auto dot = [](const double* x, const double* y) { return x[0] * y[0] + x[1] * y[1] + x[2] * y[2]; };
    double ab[3], ac[3], ap[3], bp[3], cp[3], q[3];
    sub(b, a, ab), sub(c, a, ac), sub(p, a, ap);
    auto at = [&](double u, double v) { for (int k = 0; k < 3; ++k) q[k] = a[k] + u * ab[k] + v * ac[k]; };
    double d1 = dot(ab, ap), d2 = dot(ac, ap);
    if (d1 <= 0 && d2 <= 0) at(0, 0);
    else {
      sub(p, b, bp);
      double d3 = dot(ab, bp), d4 = dot(ac, bp);
      if (d3 >= 0 && d4 <= d3) at(1, 0);
      else {
        double vc = d1 * d4 - d3 * d2;
        if (vc <= 0 && d1 >= 0 && d3 <= 0) at(d1 / (d1 - d3), 0);
        else {
          sub(p, c, cp);
          double d5 = dot(ab, cp), d6 = dot(ac, cp);
          if (d6 >= 0 && d5 <= d6) at(0, 1);
          else {
            double vb = d5 * d2 - d1 * d6;
            if (vb <= 0 && d2 >= 0 && d6 <= 0) at(0, d2 / (d2 - d6));
            else {
              double va = d3 * d6 - d5 * d4;
              if (va <= 0 && (d4 - d3) >= 0 && (d5 - d6) >= 0) {
                double w = (d4 - d3) / ((d4 - d3) + (d5 - d6));
                at(1 - w, w);
              } else {
                double den = 1 / (va + vb + vc);
                at(vb * den, vc * den);
              }
            }
          }
        }
      }
    }
    double d[3];
    sub(p, q, d);
    return dot(d, d);
  };
  auto brute = [&](const Mesh& from, const Mesh& to) {
    std::vector<double> s = sample_surface(from, so);
    double sum = 0;
    for (size_t i = 0; i < s.size(); i += 3) {
      double best = 1e300;
      for (size_t t = 0; t < to.triangle_count(); ++t) {
        const uint32_t* f = &to.triangles[3 * t];
        best = std::min(best, point_triangle_d2(&s[i], &to.positions[3 * f[0]], &to.positions[3 * f[1]],
                                                &to.positions[3 * f[2]]));
      }
      sum += best;
    }
    return sum / double(s.size() / 3);
  };
  EXPECT_NEAR(e->ref_to_test.mse, brute(a, b), 1e-12);
  EXPECT_NEAR(e->test_to_ref.mse, brute(b, a), 1e-12);
  EXPECT_NEAR(e->vertex_max.value_or(0), 0.02, 1e-6);
}

TEST(FrameError, MissingPartCountsInOneDirection) {
  // The test mesh lacks half of the reference: reference samples on the
  // missing half are far, test samples are all on the reference.
  Mesh ref = test::grid(10, 10);
  Mesh half = test::grid(10, 5);
  auto e = measure_frame_error(ref, half);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->test_to_ref.max, 0.0);
  EXPECT_NEAR(e->ref_to_test.max, 0.5, 1e-6);
  EXPECT_NEAR(e->hausdorff, 0.5, 1e-6);
  EXPECT_FALSE(e->vertex_max.has_value());
}

TEST(FrameError, DegenerateOnlyMeshIsAnError) {
  Mesh m;
  m.positions = {0, 0, 0, 1, 0, 0, 2, 0, 0};
  m.triangles = {0, 1, 2};
  auto e = measure_frame_error(test::square(), m);
  ASSERT_FALSE(e.ok());
  EXPECT_NE(e.status().message().find("non-degenerate"), std::string::npos);
}

// A zero-area face away from the surface (its corners coincide): its vertices
// were sampled, but the surface query skips such faces, so a mesh measured
// against itself had a Hausdorff distance of 0.47 (found by the bad-input
// CLI test, tests/cli/hard_meshes_test.sh).
TEST(FrameError, ZeroAreaFaceAwayFromTheSurfaceIsNotSampled) {
  Mesh m = test::square();
  const uint32_t base = static_cast<uint32_t>(m.vertex_count());
  for (int i = 0; i < 3; ++i) m.positions.insert(m.positions.end(), {0.3f, 0.3f, 0.5f});
  m.triangles.insert(m.triangles.end(), {base, base + 1, base + 2});
  auto e = measure_frame_error(m, m);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(e->hausdorff, 0.0);
  EXPECT_EQ(e->mse, 0.0);
}

TEST(SurfaceSampling, OriginsNameEachSamplesVertexOrTriangle) {
  // The tracker measures eval's samples itself, starting each search near
  // its answer: the samples are eval's, each vertex sample is its vertex and
  // each area sample lies in its triangle.
  Mesh m = test::grid(6, 5);
  m.positions.insert(m.positions.end(), {9.f, 9.f, 9.f});  // on no face: no sample
  const SamplingOptions so;
  const SurfaceSamples s = sample_surface_with_origins(m, so);
  EXPECT_EQ(s.points, sample_surface(m, so));
  ASSERT_EQ(s.points.size(), 3 * s.origin.size());
  EXPECT_EQ(s.vertex_samples, m.vertex_count() - 1);
  EXPECT_GE(s.origin.size() - s.vertex_samples, so.min_area_samples);
  for (size_t i = 0; i < s.vertex_samples; ++i)
    for (int c = 0; c < 3; ++c) EXPECT_EQ(s.points[3 * i + c], m.positions[3 * size_t(s.origin[i]) + c]) << i;
  for (size_t i = s.vertex_samples; i < s.origin.size(); ++i) {
    ASSERT_LT(s.origin[i], m.triangle_count());
    const uint32_t* f = &m.triangles[3 * size_t(s.origin[i])];
    // Inside the triangle: the sub-triangles' areas (in the grid's plane) sum to its own.
    auto area = [](const double* a, const double* b, const double* c) {
      return std::abs((b[0] - a[0]) * (c[1] - a[1]) - (b[1] - a[1]) * (c[0] - a[0]));
    };
    double corner[3][3];
    for (int k = 0; k < 3; ++k)
      for (int c = 0; c < 3; ++c) corner[k][c] = m.positions[3 * size_t(f[k]) + c];
    const double* p = &s.points[3 * i];
    const double whole = area(corner[0], corner[1], corner[2]);
    ASSERT_GT(whole, 0) << i;
    const double parts = area(p, corner[1], corner[2]) + area(corner[0], p, corner[2]) + area(corner[0], corner[1], p);
    EXPECT_NEAR(parts, whole, 1e-9 * whole) << i;
  }
}

// Colours as a function of position, RGB.
Mesh colored(Mesh m, double (*red)(const float* p)) {
  m.color_channels = 3;
  m.colors.resize(3 * m.vertex_count());
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    m.colors[3 * v] = static_cast<uint8_t>(std::lround(red(&m.positions[3 * v])));
    m.colors[3 * v + 1] = 40;
    m.colors[3 * v + 2] = 200;
  }
  return m;
}

TEST(ColorError, OnlyWhenBothCarryColoursAndZeroForTheSame) {
  const Mesh plain = test::grid(8, 8);
  const Mesh red = colored(plain, [](const float* p) { return 255.0 * p[0]; });
  auto same = measure_frame_error(red, red);
  ASSERT_TRUE(same.ok()) << same.status().message();
  ASSERT_TRUE(same->color_rms.has_value());
  EXPECT_EQ(*same->color_rms, 0.0);
  EXPECT_TRUE(std::isinf(*same->color_psnr_db));
  auto one_side = measure_frame_error(red, plain);
  ASSERT_TRUE(one_side.ok());
  EXPECT_FALSE(one_side->color_rms.has_value());
  EXPECT_FALSE(one_side->color_psnr_db.has_value());
}

TEST(ColorError, AShiftOfOneChannelIsItsRmsOverTheThree) {
  const Mesh a = colored(test::grid(6, 6), [](const float*) { return 100.0; });
  const Mesh b = colored(test::grid(6, 6), [](const float*) { return 130.0; });
  auto e = measure_frame_error(a, b);
  ASSERT_TRUE(e.ok()) << e.status().message();
  const double rms = 30.0 / std::sqrt(3.0);
  EXPECT_NEAR(*e->color_rms, rms, 1e-9);
  EXPECT_NEAR(*e->color_psnr_db, 20 * std::log10(255.0 / rms), 1e-9);
  EXPECT_EQ(e->mse, 0.0);  // the geometry is the same
}

// Each sample's colour is interpolated where it lies and where its closest
// point lies: a linear ramp over two different triangulations of the same
// square measures (almost) nothing, though no vertex of one is a vertex of
// the other; a vertex-to-nearest-vertex comparison would see the ramp's steps.
TEST(ColorError, ColoursAreInterpolatedAtTheClosestPoint) {
  auto ramp = [](const float* p) { return 50.0 + 150.0 * p[0]; };
  const Mesh fine = colored(test::grid(10, 10), ramp);
  const Mesh coarse = colored(test::grid(3, 3), ramp);
  auto e = measure_frame_error(fine, coarse);
  ASSERT_TRUE(e.ok()) << e.status().message();
  // Only each vertex colour's rounding to a byte remains (at most 0.5).
  EXPECT_LT(*e->color_rms, 0.5);
  // The ramp against a flat colour of its mean: a real difference.
  const Mesh flat = colored(test::grid(3, 3), [](const float*) { return 125.0; });
  auto far = measure_frame_error(fine, flat);
  ASSERT_TRUE(far.ok());
  EXPECT_GT(*far->color_rms, 20.0);
}

// Review of the colour term: a sample on a seam read whichever side's
// triangle its search returned, and a seamed mesh measured 19 of 255
// against itself (22.6 dB); either side's colour is the seam's.
TEST(ColorError, ASeamMeasuresNothingAgainstItself) {
  const Mesh m = test::seamed_grid(8);
  ASSERT_GT(m.vertex_count(), test::grid(8, 8).vertex_count());
  auto e = measure_frame_error(m, m);
  ASSERT_TRUE(e.ok()) << e.status().message();
  EXPECT_EQ(*e->color_rms, 0.0);
  // The seam still counts against a surface of one colour.
  Mesh red = m;
  for (size_t v = 0; v < red.vertex_count(); ++v) red.colors[3 * v] = 255, red.colors[3 * v + 2] = 0;
  auto against_red = measure_frame_error(m, red);
  ASSERT_TRUE(against_red.ok());
  EXPECT_GT(*against_red->color_rms, 100.0);
}

TEST(KgError, MatchesTheDefinition) {
  Mesh a = test::square(0.f), b = a;
  b.positions[0] += 0.1f;
  KgErrorAccumulator kg;
  ASSERT_TRUE(kg.add(a, b));
  // ||A - A~|| = 0.1; per-frame centroid (0.5, 0.5, 0): spread^2 = 4 * 0.5 = 2.
  EXPECT_NEAR(*kg.value(), 100.0 * double(0.1f) / std::sqrt(2.0), 1e-6);
  EXPECT_FALSE(kg.add(a, test::cube()));
  EXPECT_FALSE(kg.value().has_value());
}

TEST(Summary, CapsInfiniteFrames) {
  FrameError exact;
  exact.psnr_db = INFINITY;
  FrameError lossy;
  lossy.psnr_db = 60;
  lossy.mse = 4e-6;
  lossy.hausdorff = 0.01;
  SequenceSummary s = summarize({exact, lossy}, std::nullopt);
  EXPECT_DOUBLE_EQ(s.psnr_db_mean, (kPsnrCapDb + 60) / 2);
  EXPECT_DOUBLE_EQ(s.psnr_db_min, 60);
  EXPECT_DOUBLE_EQ(s.rms, std::sqrt(2e-6));
  EXPECT_DOUBLE_EQ(s.hausdorff_max, 0.01);
}

}  // namespace
}  // namespace ultron
