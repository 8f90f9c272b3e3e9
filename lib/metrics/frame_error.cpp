#include <algorithm>
#include <cmath>
#include <limits>

#include "ultron/metrics.h"

namespace ultron {
namespace {

// The colour side of a direction: both meshes' colours, and where its mean
// squared difference goes.
struct ColorDirection {
  const SurfaceColors& from;
  const SurfaceColors& to;
  double* mse;
};

// Distances under `zero_below` are rounding noise of the closest-point
// computation (float32 meshes carry about 7 digits), not error. With
// `color`, each sample's closest point serves its colour too (one search a
// sample, as without colours).
DirectionalError measure_direction(const SurfaceSamples& samples, const SurfaceQuery& surface, double zero_below,
                                   const std::optional<ColorDirection>& color = std::nullopt) {
  DirectionalError e;
  e.samples = samples.origin.size();
  if (e.samples == 0) {
    if (color) *color->mse = 0;
    return e;
  }
  double sum = 0, sum_sq = 0, color_sum = 0;
  for (size_t i = 0; i < e.samples; ++i) {
    const double* p = &samples.points[3 * i];
    double d2;
    if (color) {
      const SurfaceQuery::Hit hit = surface.closest(p);
      d2 = hit.squared_distance;
      color_sum += color_difference_squared(color->from, samples, i, color->to, hit);
    } else {
      d2 = surface.squared_distance(p);
    }
    if (d2 < zero_below * zero_below) d2 = 0;
    const double d = std::sqrt(d2);
    sum += d;
    sum_sq += d2;
    e.max = std::max(e.max, d);
  }
  e.mean = sum / double(e.samples);
  e.mse = sum_sq / double(e.samples);
  if (color) *color->mse = color_sum / (3.0 * double(e.samples));
  return e;
}

}  // namespace

Result<FrameError> measure_frame_error(const Mesh& reference, const Mesh& test, const SamplingOptions& options) {
  ULTRON_RETURN_IF_ERROR(validate_mesh(reference).with_context("reference"));
  auto ref_surface = SurfaceQuery::build(reference);
  if (!ref_surface.ok()) return ref_surface.status().with_context("reference");
  return measure_frame_error(reference, **ref_surface, test, options);
}

Result<FrameError> measure_frame_error(const Mesh& reference, const SurfaceQuery& ref_surface, const Mesh& test,
                                       const SamplingOptions& options) {
  ULTRON_RETURN_IF_ERROR(validate_mesh(reference).with_context("reference"));
  ULTRON_RETURN_IF_ERROR(validate_mesh(test).with_context("test"));
  auto test_surface = SurfaceQuery::build(test);
  if (!test_surface.ok()) return test_surface.status().with_context("test");

  FrameError e;
  e.peak = compute_bounds(reference).diagonal();
  const double zero_below = kDistanceResolution * std::max(e.peak, compute_bounds(test).diagonal());
  const SurfaceSamples ref_samples = sample_surface_with_origins(reference, options);
  const SurfaceSamples test_samples = sample_surface_with_origins(test, options);
  if (colors_comparable(reference, test)) {
    const SurfaceColors ref_colors(reference), test_colors(test);
    double color_mse[2];
    e.ref_to_test = measure_direction(ref_samples, **test_surface, zero_below,
                                      ColorDirection{ref_colors, test_colors, &color_mse[0]});
    e.test_to_ref = measure_direction(test_samples, ref_surface, zero_below,
                                      ColorDirection{test_colors, ref_colors, &color_mse[1]});
    const double worse = std::max(color_mse[0], color_mse[1]);
    e.color_rms = std::sqrt(worse);
    e.color_psnr_db = color_psnr_db(worse);
  } else {
    e.ref_to_test = measure_direction(ref_samples, **test_surface, zero_below);
    e.test_to_ref = measure_direction(test_samples, ref_surface, zero_below);
  }
  e.mse = std::max(e.ref_to_test.mse, e.test_to_ref.mse);
  e.rms = std::sqrt(e.mse);
  e.mean = std::max(e.ref_to_test.mean, e.test_to_ref.mean);
  e.hausdorff = std::max(e.ref_to_test.max, e.test_to_ref.max);
  e.psnr_db = e.mse > 0 ? 10.0 * std::log10(e.peak * e.peak / e.mse) : std::numeric_limits<double>::infinity();

  if (same_connectivity(reference, test)) {
    double max_d = 0, sum_sq = 0;
    for (size_t i = 0; i < reference.positions.size(); i += 3) {
      double d2 = 0;
      for (int k = 0; k < 3; ++k) {
        const double d = double(reference.positions[i + k]) - test.positions[i + k];
        d2 += d * d;
      }
      sum_sq += d2;
      max_d = std::max(max_d, std::sqrt(d2));
    }
    e.vertex_max = max_d;
    e.vertex_rms = std::sqrt(sum_sq / double(reference.vertex_count()));
  }
  return e;
}

bool KgErrorAccumulator::add(const Mesh& reference, const Mesh& test) {
  if (!valid_) return false;
  if (!same_connectivity(reference, test)) {
    valid_ = false;
    return false;
  }
  const size_t n = reference.vertex_count();
  double centroid[3] = {0, 0, 0};
  for (size_t i = 0; i < n; ++i)
    for (int k = 0; k < 3; ++k) centroid[k] += reference.positions[3 * i + k];
  for (double& c : centroid) c /= double(n);
  for (size_t i = 0; i < n; ++i) {
    for (int k = 0; k < 3; ++k) {
      const double a = reference.positions[3 * i + k];
      const double d = a - test.positions[3 * i + k];
      error_sq_ += d * d;
      spread_sq_ += (a - centroid[k]) * (a - centroid[k]);
    }
  }
  ++frames_;
  return true;
}

std::optional<double> KgErrorAccumulator::value() const {
  if (!valid_ || frames_ == 0 || !(spread_sq_ > 0)) return std::nullopt;
  return 100.0 * std::sqrt(error_sq_) / std::sqrt(spread_sq_);
}

SequenceSummary summarize(const std::vector<FrameError>& frames, std::optional<double> kg_error) {
  SequenceSummary s;
  s.frames = frames.size();
  s.kg_error = kg_error;
  if (frames.empty()) return s;
  double psnr_sum = 0, mse_sum = 0, mean_sum = 0;
  s.psnr_db_min = std::numeric_limits<double>::infinity();
  bool all_vertex = true, all_color = true;
  double vmax = 0, vsq = 0, color_psnr_sum = 0, color_mse_sum = 0;
  for (const auto& f : frames) {
    const double p = capped_psnr(f.psnr_db);
    psnr_sum += p;
    s.psnr_db_min = std::min(s.psnr_db_min, p);
    mse_sum += f.mse;
    mean_sum += f.mean;
    s.hausdorff_max = std::max(s.hausdorff_max, f.hausdorff);
    if (f.vertex_max) {
      vmax = std::max(vmax, *f.vertex_max);
      vsq += *f.vertex_rms * *f.vertex_rms;
    } else {
      all_vertex = false;
    }
    if (f.color_rms) {
      color_psnr_sum += capped_psnr(*f.color_psnr_db);
      color_mse_sum += *f.color_rms * *f.color_rms;
    } else {
      all_color = false;
    }
  }
  s.psnr_db_mean = psnr_sum / double(frames.size());
  s.rms = std::sqrt(mse_sum / double(frames.size()));
  s.mean = mean_sum / double(frames.size());
  if (all_vertex) {
    s.vertex_max = vmax;
    s.vertex_rms = std::sqrt(vsq / double(frames.size()));
  }
  if (all_color) {
    s.color_psnr_db_mean = color_psnr_sum / double(frames.size());
    s.color_rms = std::sqrt(color_mse_sum / double(frames.size()));
  }
  return s;
}

}  // namespace ultron
