// Geometric error between meshes, with the one definition used everywhere
// (design.md §6): surface samples of each mesh, point-to-surface distances both
// ways, RMS / mean / Hausdorff, PSNR with the reference bounding-box diagonal as
// peak. Distances are in the meshes' units.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <vector>

#include "ultron/mesh.h"

namespace ultron {

// Closest points on a triangle surface (a CGAL AABB tree, built once).
// Degenerate triangles are left out of the tree; a mesh with none left is an error.
class SurfaceQuery {
 public:
  // `accelerate`: also build CGAL's search tree for queries without a hint
  // (worth it for many unhinted queries; skipped when queries bring hints).
  static Result<std::unique_ptr<SurfaceQuery>> build(const Mesh& mesh, bool accelerate = true);
  ~SurfaceQuery();

  struct Hit {
    std::array<double, 3> point;
    uint32_t triangle;   // index into the mesh's triangles
    double squared_distance;
  };
  Hit closest(const double query[3]) const;
  // The same, starting the search from a hit known to be near (a previous
  // iteration's answer): much faster when the query moved little.
  Hit closest(const double query[3], const Hit& hint) const;
  double squared_distance(const double query[3]) const;

 private:
  SurfaceQuery();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

struct SamplingOptions {
  // Area-uniform samples per triangle on average, in addition to every vertex
  // used by a triangle.
  double samples_per_triangle = 1.0;
  size_t min_area_samples = 2000;
};

// Deterministic surface samples: the referenced vertices, then area-uniform
// stratified points (the same mesh always gives the same samples).
std::vector<double> sample_surface(const Mesh& mesh, const SamplingOptions& options = {});

// The same samples with where each came from, for a caller that measures
// them itself and starts each search near its answer (the tracker's
// key-frame decision measures what ultron eval measures).
struct SurfaceSamples {
  std::vector<double> points;    // 3 per sample: the vertex samples, then the area samples
  std::vector<uint32_t> origin;  // per sample: its vertex (vertex samples) or its triangle
  size_t vertex_samples = 0;
};
SurfaceSamples sample_surface_with_origins(const Mesh& mesh, const SamplingOptions& options = {});

// Barycentric coordinates of p in triangle (a, b, c) (p is on the triangle;
// a degenerate triangle gives (1, 0, 0)).
void barycentric(const double* p, const float* a, const float* b, const float* c, double w[3]);

// Colour error, alongside the geometric one when both meshes carry colours
// (RGB or RGBA; the first three channels are compared, in 0-255 units): each
// sample's colour on its own surface (its vertex's, or interpolated over its
// triangle) against the colour interpolated at its closest point on the
// other surface. PSNR with 255 as peak.
constexpr double kColorPeak = 255.0;
bool colors_comparable(const Mesh& a, const Mesh& b);
// A mesh's colours as the colour error reads them (the mesh is kept by
// reference): at a point of a triangle, interpolated from its corners. A
// seam, coincident vertices of different colours (a capture's colours split
// along texture seams), has either side's colour: where a corner has copies,
// the copies whose colour comes nearest the one compared are taken, so a
// mesh measures nothing against itself whichever side a search lands on.
class SurfaceColors {
 public:
  explicit SurfaceColors(const Mesh& mesh);
  void vertex(uint32_t v, double out[3]) const;
  // Sample i's own colour: its vertex's, or interpolated over its triangle.
  void of_sample(const SurfaceSamples& samples, size_t i, double out[3]) const;
  // The colour at `hit` (on hit.triangle) nearest `wanted` over its seams'
  // copies (`seams` false: the triangle's own corners).
  void at(const SurfaceQuery::Hit& hit, const double wanted[3], double out[3], bool seams = true) const;

 private:
  const Mesh& mesh_;
  std::vector<uint32_t> next_copy_;  // per vertex, the next at the same position (a ring; itself alone)
};

// The squared colour difference (summed over the three channels) between
// sample i of `from` and its closest point on `to`, `hit`: the colour
// error's mean squared difference is their mean over a direction's samples,
// divided by 3.
double color_difference_squared(const SurfaceColors& from, const SurfaceSamples& samples, size_t i,
                                const SurfaceColors& to, const SurfaceQuery::Hit& hit);
double color_psnr_db(double mse);  // +inf when mse == 0

struct DirectionalError {
  double mean = 0;  // mean distance
  double mse = 0;   // mean squared distance
  double max = 0;
  size_t samples = 0;
};

struct FrameError {
  DirectionalError ref_to_test;  // samples of the reference measured against the test surface
  DirectionalError test_to_ref;
  double mse = 0;          // max of the two directions' mse
  double rms = 0;          // sqrt(mse)
  double mean = 0;         // max of the two directions' means
  double hausdorff = 0;    // max of the two directions' max
  double peak = 0;         // bounding-box diagonal of the reference
  double psnr_db = 0;      // 10 log10(peak^2 / mse); +inf when mse == 0
  // Only when both meshes have the same vertex count and triangle list.
  std::optional<double> vertex_max;
  std::optional<double> vertex_rms;
  // Only when both carry colours: the worse direction's RMS colour
  // difference (0-255) and its PSNR.
  std::optional<double> color_rms;
  std::optional<double> color_psnr_db;
};

// Point-to-surface distances below this fraction of the larger bounding-box
// diagonal count as zero: they are rounding noise (float32 has ~7 digits), so
// identical meshes measure exactly 0 and an infinite PSNR.
constexpr double kDistanceResolution = 1e-9;

// Reported in place of +inf (JSON has no infinity): identical frames.
constexpr double kPsnrCapDb = 999.0;
inline double capped_psnr(double psnr_db) { return psnr_db > kPsnrCapDb ? kPsnrCapDb : psnr_db; }

Result<FrameError> measure_frame_error(const Mesh& reference, const Mesh& test, const SamplingOptions& options = {});
// The same with the reference's surface query already built (a tracker
// measures many candidates against one frame).
Result<FrameError> measure_frame_error(const Mesh& reference, const SurfaceQuery& reference_surface, const Mesh& test,
                                       const SamplingOptions& options = {});

// Karni-Gotsman error over a constant-connectivity sequence:
// 100 * ||A - A~||_F / ||A - E(A)||_F with E(A) the per-frame centroid.
class KgErrorAccumulator {
 public:
  // Returns false (and stops accumulating) when connectivity differs.
  bool add(const Mesh& reference, const Mesh& test);
  std::optional<double> value() const;

 private:
  double error_sq_ = 0;
  double spread_sq_ = 0;
  bool valid_ = true;
  size_t frames_ = 0;
};

struct SequenceSummary {
  size_t frames = 0;
  double psnr_db_mean = 0;  // of capped per-frame values
  double psnr_db_min = 0;
  double rms = 0;           // sqrt of the mean of per-frame mse
  double mean = 0;          // mean of per-frame means
  double hausdorff_max = 0;
  std::optional<double> vertex_max;
  std::optional<double> vertex_rms;
  std::optional<double> kg_error;
  std::optional<double> color_psnr_db_mean;  // when every frame has a colour error (capped values)
  std::optional<double> color_rms;           // sqrt of the mean of per-frame colour mse
};

SequenceSummary summarize(const std::vector<FrameError>& frames, std::optional<double> kg_error);

}  // namespace ultron
