#include <algorithm>
#include <cmath>
#include <limits>

#include "deformation_graph.h"
#include "registration.h"
#include "surface_fit.h"
#include "surface_transfer.h"
#include "two_cores.h"
#include "ultron/tracking.h"

namespace ultron {

using tracking::DeformationGraph;
using tracking::NodeTransform;

namespace {

// Per frame vertex, a key vertex that landed on a frame triangle around it
// (UINT32_MAX where none did): searches from the frame side start there, so
// the deformed key's trees need no search tree of their own.
std::vector<uint32_t> key_vertices_near(const Mesh& target, const std::vector<uint32_t>& landed) {
  std::vector<uint32_t> key_on_triangle(target.triangle_count(), UINT32_MAX);
  for (uint32_t v = 0; v < landed.size(); ++v)
    if (landed[v] != UINT32_MAX && key_on_triangle[landed[v]] == UINT32_MAX) key_on_triangle[landed[v]] = v;
  std::vector<uint32_t> key_near(target.vertex_count(), UINT32_MAX);
  for (size_t tri = 0; tri < target.triangle_count(); ++tri) {
    if (key_on_triangle[tri] == UINT32_MAX) continue;
    for (int k = 0; k < 3; ++k) {
      uint32_t& slot = key_near[target.triangles[3 * tri + k]];
      if (slot == UINT32_MAX) slot = key_on_triangle[tri];
    }
  }
  return key_near;
}

// The frame as the metric searches it: a walk from a start triangle, the
// tree beyond `reach` (or always, from where the walk ended, when exact).
struct FrameSide {
  const tracking::SurfaceWalk& walk;
  const SurfaceQuery& tree;
  const float* positions;
  double reach;  // a tenth of the frame's mean edge

  SurfaceQuery::Hit closest(const double* p, uint32_t start, bool exact) const {
    return tracking::closest_exactly(walk, tree, positions, p, start, exact ? 0.0 : reach);
  }
};

}  // namespace

struct MeshTracker::Impl {
  TrackerOptions options;
  Mesh key;
  DeformationGraph graph;
  std::unique_ptr<tracking::Registrar> registrar;
  std::vector<NodeTransform> transforms;
  // The key's vertices in the last two accepted frames (for velocity);
  // frames_tracked counts how many of them are real.
  std::vector<double> last, before_last;
  int frames_tracked = 0;
  std::vector<uint32_t> nearest_sample;  // per vertex, the registration sample fewest edges away
  std::vector<uint32_t> vertex_triangle;  // per key vertex, one non-degenerate triangle using it
  tracking::FitKey fit_key;
  // Bad triangles a deformation may have (TrackerOptions::max_bad_triangles
  // of the key's): the fit spends it, and one more refuses the frame.
  size_t bad_triangle_budget = 0;
  TrackingReport report;

  // ultron eval's symmetric metric on eval's samples: the key (`key_mesh`)
  // to the frame, its vertices' distances bounded by `distance` and asked
  // exactly of `key_vertex(vertex)`, its area samples searched on `frame`
  // from the triangle one of their corners landed on (`landed`, per key
  // vertex); the frame's samples to the key's surface (`key_surface`,
  // searches started from `key_near`). Each
  // side first bounded (walks taken within a tenth of an edge, as the fit
  // takes them), and measured exactly when its bound is over
  // options.measure_exactly_over. On a sample of vertices alone (every
  // fifth frame vertex) the frame side had come out 1.5 times under eval's
  // on tvm-mitch, whose error is a few dozen vertices where the key lacks a
  // part. Fills the report's distances; returns the RMS over the frame's
  // diagonal.
  //
  // When both carry colours, the colour term too (color_rms, below): the
  // report's colour RMS.
  template <typename KeyVertex>
  double measure_distortion(const Mesh& target, const FrameSide& frame, double diagonal, const Mesh& key_mesh,
                            const SurfaceQuery& key_surface, const std::vector<double>& distance,
                            const std::vector<uint32_t>& key_near, const std::vector<uint32_t>& landed,
                            KeyVertex&& key_vertex) {
    const double zero_below = kDistanceResolution * std::max(diagonal, compute_bounds(key_mesh).diagonal());
    auto counted = [&](double d2) { return d2 < zero_below * zero_below ? 0.0 : d2; };
    const SurfaceSamples key_samples = sample_surface_with_origins(key_mesh);
    const SurfaceSamples frame_samples = sample_surface_with_origins(target);
    const size_t vertex_samples = key_samples.vertex_samples;
    const std::vector<uint32_t> key_start = starts_on(key_mesh, key_samples, landed);
    const double exact_over = std::pow(options.measure_exactly_over * diagonal, 2);
    auto forward_at = [&](bool exact) {
      std::vector<double> forward(key_samples.origin.size());
      tracking::split_on_two_cores(forward.size(), [&](size_t first, size_t last) {
        for (size_t i = first; i < last; ++i) {
          const uint32_t o = key_samples.origin[i];
          double d2;
          if (i >= vertex_samples) d2 = frame.closest(&key_samples.points[3 * i], key_start[i], exact).squared_distance;
          else if (exact) d2 = key_vertex(o);
          else d2 = distance[o] * distance[o];
          forward[i] = counted(d2);
        }
      });
      double sum = 0;
      for (double d2 : forward) sum += d2;
      return forward.empty() ? 0.0 : sum / double(forward.size());
    };
    // Each side exact only when its bound is over: the larger decides.
    double forward_mse = forward_at(false);
    if (forward_mse > exact_over) forward_mse = forward_at(true);
    const double backward_mse =
        tracking::frame_samples_to_key(target, frame_samples, key_surface, registrar->key_walk(), key_mesh.positions,
                                       key_near, vertex_triangle, zero_below, fit_key.walk_reach, exact_over);
    const double mse = std::max(forward_mse, backward_mse);
    report.rms = std::sqrt(mse);
    report.to_frame_rms = std::sqrt(forward_mse);
    report.from_frame_rms = std::sqrt(backward_mse);
    report.psnr_db = mse > 0 ? 10 * std::log10(diagonal * diagonal / mse) : std::numeric_limits<double>::infinity();
    if (colors_comparable(key_mesh, target))
      report.color_rms = color_rms(target, frame, frame_samples, key_mesh, key_samples, key_start, key_surface, key_near);
    return report.rms / std::max(diagonal, 1e-30);
  }

  // ultron eval's colour RMS (0-255, the worse direction) of the key's
  // samples against the frame and the frame's against the key, each closest
  // point exact: the key's found on `frame` from `key_start`, the frame's on
  // the key by its walk and tree, starting from `key_near` (per frame vertex,
  // a key vertex near it).
  double color_rms(const Mesh& target, const FrameSide& frame, const SurfaceSamples& frame_samples,
                   const Mesh& key_mesh, const SurfaceSamples& key_samples, const std::vector<uint32_t>& key_start,
                   const SurfaceQuery& key_surface, const std::vector<uint32_t>& key_near) {
    std::vector<uint32_t> key_triangle_near(key_near.size(), UINT32_MAX);
    for (size_t v = 0; v < key_near.size(); ++v)
      if (key_near[v] != UINT32_MAX) key_triangle_near[v] = vertex_triangle[key_near[v]];
    const std::vector<uint32_t> frame_start = starts_on(target, frame_samples, key_triangle_near);
    const SurfaceColors key_colors(key_mesh), frame_colors(target);
    std::vector<double> to_frame(key_start.size()), to_key(frame_start.size());
    tracking::on_two_cores(
        [&] {
          for (size_t i = 0; i < to_frame.size(); ++i)
            to_frame[i] = color_difference_squared(key_colors, key_samples, i, frame_colors,
                                                   frame.closest(&key_samples.points[3 * i], key_start[i], true));
        },
        [&] {
          for (size_t i = 0; i < to_key.size(); ++i) {
            const SurfaceQuery::Hit hit = tracking::closest_exactly(
                registrar->key_walk(), key_surface, key_mesh.positions.data(), &frame_samples.points[3 * i],
                frame_start[i], 0.0);
            to_key[i] = color_difference_squared(frame_colors, frame_samples, i, key_colors, hit);
          }
        });
    auto mean = [](const std::vector<double>& d2) {
      double sum = 0;
      for (double x : d2) sum += x;
      return d2.empty() ? 0.0 : sum / (3.0 * double(d2.size()));
    };
    return std::sqrt(std::max(mean(to_frame), mean(to_key)));
  }

  // Per sample of `mesh`, a triangle of the other surface to start its
  // search from: its vertex's `near` (per vertex of `mesh`), or the first
  // of its triangle's corners' that has one.
  static std::vector<uint32_t> starts_on(const Mesh& mesh, const SurfaceSamples& samples,
                                         const std::vector<uint32_t>& near) {
    std::vector<uint32_t> start(samples.origin.size(), UINT32_MAX);
    for (size_t i = 0; i < start.size(); ++i) {
      const uint32_t o = samples.origin[i];
      if (i < samples.vertex_samples) {
        start[i] = near[o];
        continue;
      }
      for (int k = 0; k < 3 && start[i] == UINT32_MAX; ++k) start[i] = near[mesh.triangles[3 * size_t(o) + k]];
    }
    return start;
  }

  // `known` (on the key's triangles; `positions`, its positions as doubles)
  // against `target`, as track() measures.
  Result<double> measure_known(const Mesh& target, const Mesh& known, const std::vector<double>& positions);

  // The report's colour RMS in a tolerance's units (over the peak, 255).
  std::optional<double> color_distortion() const {
    if (!report.color_rms) return std::nullopt;
    return *report.color_rms / kColorPeak;
  }

  // A frame's report starts from nothing but the segment's graph.
  void new_report() {
    report = TrackingReport{};
    report.graph_nodes = graph.size();
  }

  // The key's vertices in an accepted frame: the next frames' motion prior.
  void follow(std::vector<double> positions) {
    before_last = std::move(last);
    last = std::move(positions);
    ++frames_tracked;
  }
};

MeshTracker::MeshTracker(TrackerOptions options) : impl_(std::make_unique<Impl>()) { impl_->options = options; }
MeshTracker::~MeshTracker() = default;
const TrackingReport& MeshTracker::last_report() const { return impl_->report; }

void MeshTracker::start_segment(const Mesh& key, size_t frame_vertices) {
  Impl& s = *impl_;
  s.key = key;
  s.graph = tracking::build_deformation_graph(s.key, tracking::graph_nodes_for(frame_vertices, s.options));
  tracking::RegistrationOptions ro;
  ro.iterations = s.options.iterations;
  ro.max_samples = s.options.max_samples;
  ro.smooth_start = s.options.stiffness_start;
  ro.smooth_end = s.options.stiffness_end;
  ro.reject_start = s.options.reject_spacings;
  ro.frame_pairs = s.options.frame_pairs;
  s.registrar = std::make_unique<tracking::Registrar>(s.key, s.graph, ro);
  s.nearest_sample = tracking::nearest_along_edges(s.key, s.registrar->samples());
  s.vertex_triangle.assign(s.key.vertex_count(), UINT32_MAX);
  for (uint32_t tri = 0; tri < s.key.triangle_count(); ++tri) {
    const uint32_t* f = &s.key.triangles[3 * tri];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;
    for (int k = 0; k < 3; ++k)
      if (s.vertex_triangle[f[k]] == UINT32_MAX) s.vertex_triangle[f[k]] = tri;
  }
  s.fit_key = tracking::make_fit_key(s.key);
  s.bad_triangle_budget = static_cast<size_t>(s.options.max_bad_triangles * double(s.key.triangle_count()));
  s.transforms.assign(s.graph.size(), NodeTransform{});
  s.last.assign(s.key.positions.begin(), s.key.positions.end());
  s.before_last = s.last;
  s.frames_tracked = 0;
}

Result<FrameTracker::Tracked> MeshTracker::track(const Mesh& target) {
  Impl& s = *impl_;
  if (!s.registrar) return invalid_argument("tracker has no key frame");
  std::unique_ptr<SurfaceQuery> surface;
  ULTRON_ASSIGN_OR_RETURN(const tracking::Target t, tracking::build_target(target, &surface));

  // Motion prediction: the key's vertices moved on with their last velocity.
  std::vector<double> prior(s.last.size());
  for (size_t i = 0; i < prior.size(); ++i) prior[i] = 2 * s.last[i] - s.before_last[i];
  tracking::RegistrationResult reg = s.registrar->solve(t, s.transforms, s.frames_tracked >= 1 ? &prior : nullptr);
  // Folds are judged against the registration's local rotations, not the
  // key's normals: over a segment whole parts turn past 90 degrees.
  const std::vector<std::array<double, 3>> turned = tracking::turned_triangle_normals(s.graph, s.transforms, s.key);

  Tracked out;
  out.iterations = reg.iterations;
  Mesh deformed = s.key;
  std::vector<double> positions = reg.positions;
  s.new_report();
  s.report.registration_rms = reg.data_rms;
  // Every vertex starts its projection search from the closest point of the
  // nearest registration sample on the mesh: a few edges away, so the search
  // starts with a small radius.
  std::vector<const SurfaceQuery::Hit*> hints(positions.size() / 3, nullptr);
  for (size_t v = 0; v < hints.size(); ++v) {
    const uint32_t sample = s.nearest_sample[v];
    if (sample != UINT32_MAX) hints[v] = &reg.hits[sample];
  }
  std::vector<double> distance;
  std::vector<uint32_t> landed;  // frame triangle closest to each key vertex
  const double reach = s.options.project ? s.graph.spacing : 0.0;
  s.report.projected = tracking::project_onto(t, s.key.triangles, reach, hints, &positions, &distance, &landed).projected;

  const std::vector<uint32_t> key_near = key_vertices_near(target, landed);
  auto key_surface = [&]() {
    for (size_t i = 0; i < positions.size(); ++i) deformed.positions[i] = static_cast<float>(positions[i]);
    return SurfaceQuery::build(deformed, false);
  };

  // The frame's own surface noise is not the key's: vertices on the frame's
  // surface still leave the frame's vertices off the key's triangles. The
  // metric takes the worse of the two directions, so the key's surface is
  // fitted to the frame's in both at once (or, with no fit rounds, each key
  // vertex moves part of the way towards the frame vertices its triangles
  // were closest to, trading a little of one direction for much of the other).
  if (s.options.fit_rounds > 0) {
    tracking::FitOptions fit;
    fit.rounds = s.options.fit_rounds;
    fit.smoothness = s.options.fit_smoothness;
    fit.max_bad_triangles = s.bad_triangle_budget;
    ULTRON_ASSIGN_OR_RETURN(tracking::FitResult fitted,
                            tracking::fit_to_frame(t, s.key, s.fit_key, s.registrar->key_walk(), turned,
                                                   s.vertex_triangle, key_near, landed, fit, &positions));
    s.report.fit_reverted = fitted.reverted;
  }
  if (s.options.fit_rounds <= 0 && s.options.pull_rate > 0) {
    ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<SurfaceQuery> surface_now, key_surface());
    std::vector<double> pull(positions.size(), 0.0), weight(positions.size() / 3, 0.0);
    tracking::frame_to_key(target, *surface_now, positions, s.key.triangles, key_near, s.vertex_triangle, &pull,
                           &weight);
    const std::vector<double> before = positions;
    std::vector<char> moved(weight.size(), 0);
    for (size_t v = 0; v < weight.size(); ++v) {
      if (!(weight[v] > 0)) continue;
      const double scale = s.options.pull_rate / std::max(weight[v], 1.0);
      for (int c = 0; c < 3; ++c) positions[3 * v + c] += scale * pull[3 * v + c];
      moved[v] = 1;
    }
    tracking::undo_flips(before, s.key.triangles, &moved, &positions);
    // A vertex moved by d from where it was is at most d farther from the
    // frame: the distances the metric uses stay bounds without new searches.
    for (size_t v = 0; v < moved.size(); ++v) {
      if (!moved[v]) continue;
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += (positions[3 * v + c] - before[3 * v + c]) * (positions[3 * v + c] - before[3 * v + c]);
      distance[v] += std::sqrt(d2);
    }
  }
  // The deformed key's tree, for the metric's frame-side distances, is
  // built on one core while the other measures the key side: on
  // tvm-basketball the tree took 10-18 ms a frame alone, then the re-measure
  // 2-7 ms on both cores; both together now take 12-20 ms.
  // Key vertex v to the frame, from where it landed (closest_exactly).
  const double frame_reach = tracking::kWalkReach * t.mean_edge_length;
  auto exact_to_frame = [&](size_t v, double exact_below) {
    return tracking::closest_exactly(*t.walk, *t.surface, target.positions.data(), &positions[3 * v], landed[v],
                                     exact_below)
        .squared_distance;
  };
  Result<std::unique_ptr<SurfaceQuery>> deformed_surface = invalid_argument("deformed key's tree not built");
  tracking::on_two_cores(
      [&] { deformed_surface = key_surface(); },
      [&] {
        // The fit moves vertices off the frame's surface on purpose: measure
        // again what the metric takes, walked from the triangle the vertex
        // landed on (a bound; measure_distortion asks again exactly where
        // that matters).
        if (s.options.fit_rounds > 0) {
          for (size_t v = 0; v < distance.size(); ++v) {
            if (s.vertex_triangle[v] == UINT32_MAX) continue;
            distance[v] = std::sqrt(exact_to_frame(v, frame_reach));
          }
        }
        s.report.bad_triangles = tracking::count_bad_triangles(s.key, turned, positions);
      });
  ULTRON_RETURN_IF_ERROR(deformed_surface.status());
  tracking::transfer_attributes(t, &deformed);

  const bool ill_behaved = s.report.bad_triangles > s.bad_triangle_budget;
  const FrameSide frame{*t.walk, *t.surface, target.positions.data(), frame_reach};
  const double distortion = s.measure_distortion(target, frame, t.diagonal, deformed, **deformed_surface, distance,
                                                 key_near, landed, [&](uint32_t v) { return exact_to_frame(v, 0.0); });
  out.distortion = ill_behaved ? std::numeric_limits<double>::infinity() : distortion;
  out.color_distortion = s.color_distortion();
  s.follow(std::move(positions));
  out.deformed = std::move(deformed);
  return out;
}

Result<double> MeshTracker::Impl::measure_known(const Mesh& target, const Mesh& known,
                                                const std::vector<double>& positions) {
  if (!registrar) return invalid_argument("tracker has no key frame");
  if (known.triangles != key.triangles) return invalid_argument("known positions are not on the key's triangles");
  std::unique_ptr<SurfaceQuery> surface;
  ULTRON_ASSIGN_OR_RETURN(const tracking::Target t, tracking::build_target(target, &surface));
  const size_t n = known.vertex_count();
  std::vector<double> distance(n, 0.0);
  std::vector<uint32_t> landed(n, UINT32_MAX);
  Result<std::unique_ptr<SurfaceQuery>> known_surface = invalid_argument("known positions' tree not built");
  tracking::on_two_cores(
      [&] { known_surface = SurfaceQuery::build(known, false); },
      [&] {
        for (size_t v = 0; v < n; ++v) {
          if (vertex_triangle[v] == UINT32_MAX) continue;
          const SurfaceQuery::Hit hit = tracking::closest_anywhere(t, &positions[3 * v]);
          distance[v] = std::sqrt(hit.squared_distance);
          landed[v] = hit.triangle;
        }
      });
  ULTRON_RETURN_IF_ERROR(known_surface.status());
  new_report();
  // The key's vertices were measured by the tree: exact already.
  const FrameSide frame{*t.walk, *t.surface, target.positions.data(), tracking::kWalkReach * t.mean_edge_length};
  return measure_distortion(target, frame, t.diagonal, known, **known_surface, distance,
                            key_vertices_near(target, landed), landed,
                            [&](uint32_t v) { return distance[v] * distance[v]; });
}

Result<FrameTracker::Tracked> MeshTracker::measure(const Mesh& target, Mesh known) {
  Impl& s = *impl_;
  Tracked out;
  std::vector<double> positions(known.positions.begin(), known.positions.end());
  ULTRON_ASSIGN_OR_RETURN(out.distortion, s.measure_known(target, known, positions));
  out.color_distortion = s.color_distortion();
  s.follow(std::move(positions));
  out.deformed = std::move(known);
  return out;
}

// The key's vertices are the frame's own, on its surface (distance 0); its
// triangles' interiors and the frame's samples are measured.
Result<Distortion> MeshTracker::key_distortion(const Mesh& frame, const std::vector<uint32_t>& kept) {
  Impl& s = *impl_;
  if (!s.registrar) return invalid_argument("tracker has no key frame");
  if (kept.size() != s.key.vertex_count()) return invalid_argument("kept vertices are not the key's");
  // Each kept vertex lies on the frame's triangles around it: the searches'
  // starts, as for a tracked frame's vertices where they landed.
  std::vector<uint32_t> frame_triangle_of(frame.vertex_count(), UINT32_MAX);
  for (size_t t = 0; t < frame.triangle_count(); ++t) {
    const uint32_t* f = &frame.triangles[3 * t];
    if (f[0] == f[1] || f[1] == f[2] || f[0] == f[2]) continue;  // a walk cannot start there
    for (int c = 0; c < 3; ++c) {
      uint32_t& slot = frame_triangle_of[f[c]];
      if (slot == UINT32_MAX) slot = static_cast<uint32_t>(t);
    }
  }
  std::vector<uint32_t> landed(kept.size());
  for (size_t k = 0; k < kept.size(); ++k) {
    if (kept[k] >= frame_triangle_of.size()) return invalid_argument("kept vertices are not the frame's");
    landed[k] = frame_triangle_of[kept[k]];
  }
  // Both trees take hinted searches alone: one on each core.
  Result<std::unique_ptr<SurfaceQuery>> key_surface = invalid_argument("key's tree not built");
  Result<std::unique_ptr<SurfaceQuery>> frame_surface = invalid_argument("frame's tree not built");
  double frame_reach = 0;
  tracking::on_two_cores([&] { key_surface = SurfaceQuery::build(s.key, false); },
                         [&] {
                           frame_surface = SurfaceQuery::build(frame, false);
                           frame_reach = tracking::kWalkReach * tracking::mean_edge_length(frame.positions, frame.triangles);
                         });
  ULTRON_RETURN_IF_ERROR(key_surface.status());
  ULTRON_RETURN_IF_ERROR(frame_surface.status());
  const tracking::SurfaceWalk frame_walk(frame.triangles, frame.vertex_count());
  const FrameSide side{frame_walk, **frame_surface, frame.positions.data(), frame_reach};
  s.new_report();
  Distortion out;
  out.geometry = s.measure_distortion(frame, side, compute_bounds(frame).diagonal(), s.key, **key_surface,
                                      std::vector<double>(s.key.vertex_count(), 0.0), key_vertices_near(frame, landed),
                                      landed, [](uint32_t) { return 0.0; });
  out.color = s.color_distortion();
  return out;
}

}  // namespace ultron
