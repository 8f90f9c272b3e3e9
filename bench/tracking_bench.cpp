// Where the time of tracking a frame goes, stage by stage, on a captured
// frame pair ($ULTRON_BENCH_VARYING: a directory of frames; default
// ../shared/data/tvm-basketball, else the built-in varying sample).
#include <benchmark/benchmark.h>

#include <Eigen/SparseCholesky>
#include <random>

#include "bench_frames.h"
#include "block_cholesky.h"
#include "deformation_graph.h"
#include "key_simplification.h"
#include "registration.h"
#include "surface_transfer.h"
#include "surface_walk.h"
#include "ultron/codec.h"
#include "ultron/metrics.h"
#include "ultron/tracking.h"

namespace {

using namespace ultron;

// Merged as the encoder merges them before it tracks (StreamEncoder with a
// tolerance): a capture's seam copies would split the deformation graph.
const std::vector<Mesh>& frames() {
  static const std::vector<Mesh> frames = [] {
    std::vector<Mesh> loaded = bench::load_frames("ULTRON_BENCH_VARYING", "tvm-basketball", 10, SampleKind::kVarying);
    for (Mesh& m : loaded) m = weld_coincident_vertices(m);
    return loaded;
  }();
  return frames;
}

// The tracker as `ultron encode --tolerance 0.0003` runs it: the metric
// exact where its bound is over that tolerance.
TrackerOptions as_encoded() {
  TrackerOptions options;
  options.measure_exactly_over = 0.0003;
  return options;
}

void BM_AabbBuild(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(SurfaceQuery::build(frames()[1], state.range(0) != 0));
}

void BM_Correspondence(benchmark::State& state) {
  auto q = SurfaceQuery::build(frames()[1]);
  const Mesh& key = frames()[0];
  for (auto _ : state) {
    for (size_t v = 0; v < key.vertex_count(); v += 10) {
      const double p[3] = {key.positions[3 * v], key.positions[3 * v + 1], key.positions[3 * v + 2]};
      benchmark::DoNotOptimize((*q)->closest(p));
    }
  }
  state.counters["queries/s"] = benchmark::Counter(double((key.vertex_count() + 9) / 10), benchmark::Counter::kIsIterationInvariantRate);
}

// Closest points started next to their answer, as the surface fit and
// registration's in-between iterations ask them: each vertex of frame 1,
// moved a fifth of an edge, from the triangle the tree found for it where it
// was. Arg 0: the AABB tree given that start; 1: the walk (surface_walk.h).
void BM_NearbyClosestPoint(benchmark::State& state) {
  const Mesh& m = frames()[1];
  auto q = SurfaceQuery::build(m);
  const tracking::SurfaceWalk walk(m.triangles, m.vertex_count());
  const double offset = 0.2 * tracking::mean_edge_length(m.positions, m.triangles);
  std::vector<double> queries;
  std::vector<SurfaceQuery::Hit> starts;
  for (size_t v = 0; v < m.vertex_count(); ++v) {
    const double p[3] = {m.positions[3 * v], m.positions[3 * v + 1], m.positions[3 * v + 2]};
    starts.push_back((*q)->closest(p));
    queries.insert(queries.end(), {p[0] + offset, p[1] - offset, p[2] + offset});
  }
  for (auto _ : state) {
    for (size_t i = 0; i < starts.size(); ++i) {
      const double* p = &queries[3 * i];
      if (state.range(0)) benchmark::DoNotOptimize(walk.closest(m.positions.data(), p, starts[i].triangle));
      else benchmark::DoNotOptimize((*q)->closest(p, starts[i]));
    }
  }
  state.counters["queries/s"] = benchmark::Counter(double(starts.size()), benchmark::Counter::kIsIterationInvariantRate);
}

// Frame 0's deformation graph and registration with the tracker's defaults.
tracking::DeformationGraph key_graph() {
  const Mesh& key = frames()[0];
  return tracking::build_deformation_graph(key, tracking::graph_nodes_for(key.vertex_count(), TrackerOptions{}));
}

tracking::RegistrationOptions registration_defaults() {
  TrackerOptions defaults;
  tracking::RegistrationOptions ro;
  ro.iterations = defaults.iterations;
  ro.max_samples = defaults.max_samples;
  ro.smooth_start = defaults.stiffness_start;
  ro.smooth_end = defaults.stiffness_end;
  ro.reject_start = defaults.reject_spacings;
  ro.frame_pairs = defaults.frame_pairs;
  return ro;
}

void BM_RegistrationSolve(benchmark::State& state) {
  const Mesh& key = frames()[0];
  const tracking::DeformationGraph g = key_graph();
  tracking::Registrar reg(key, g, registration_defaults());
  auto q = SurfaceQuery::build(frames()[1]);
  const tracking::Target t = tracking::make_target(frames()[1], **q);
  for (auto _ : state) {
    std::vector<tracking::NodeTransform> tr(g.size());
    benchmark::DoNotOptimize(reg.solve(t, tr, nullptr));
  }
  state.counters["nodes"] = double(g.size());
}

// One factorization of registration's normal matrix (frame 0's pattern,
// random positive definite values): Arg 0 by Eigen's SimplicialLDLT on the
// matrix's entries (what registration used before block_cholesky.h), 1 by
// BlockCholesky on its 6x6 blocks. Counter: entries of the factor.
void BM_NormalMatrixFactorization(benchmark::State& state) {
  constexpr int K = tracking::BlockCholesky::kSize;
  const tracking::DeformationGraph g = key_graph();
  const tracking::Registrar reg(frames()[0], g, registration_defaults());
  const auto& pairs = reg.normal_blocks();
  std::mt19937 rng(1);
  std::uniform_real_distribution<double> u(-1, 1);
  std::vector<tracking::BlockCholesky::Block> values(pairs.size());
  for (size_t i = 0; i < pairs.size(); ++i) {
    values[i] = tracking::BlockCholesky::Block::NullaryExpr([&](Eigen::Index, Eigen::Index) { return u(rng); });
    if (pairs[i].first == pairs[i].second) values[i].diagonal().array() += 40.0 * K;
  }
  if (state.range(0) == 0) {
    std::vector<Eigen::Triplet<double>> entries;
    for (size_t i = 0; i < pairs.size(); ++i) {
      const auto [j, k] = pairs[i];
      for (int r = 0; r < K; ++r)
        for (int c = (j == k ? r : 0); c < K; ++c) entries.emplace_back(K * j + r, K * k + c, values[i](r, c));
    }
    Eigen::SparseMatrix<double> h(K * Eigen::Index(g.size()), K * Eigen::Index(g.size()));
    h.setFromTriplets(entries.begin(), entries.end());
    Eigen::SimplicialLDLT<Eigen::SparseMatrix<double>, Eigen::Upper> ldlt;
    ldlt.analyzePattern(h);
    for (auto _ : state) {
      ldlt.factorize(h);
      if (ldlt.info() != Eigen::Success) state.SkipWithError("not positive definite");
    }
    state.counters["factor entries"] = double(ldlt.matrixL().nestedExpression().nonZeros());
  } else {
    tracking::BlockCholesky chol;
    if (!chol.analyze(g.size(), pairs).ok()) state.SkipWithError("analyze");
    for (auto _ : state)
      if (!chol.factorize(values).ok()) state.SkipWithError("not positive definite");
    state.counters["factor entries"] = double(K * K * chol.factor_blocks() + K * (K + 1) / 2 * g.size());
  }
  state.counters["nodes"] = double(g.size());
}

// The key-frame decision's metric on frame 1 and the key tracked onto it:
// Arg 0, ultron eval's (measure_frame_error, its tree for every sample, the
// frame's tree built beforehand); 1, the tracker's on the same samples
// (MeshTracker::measure: the frame's tree, walk and kd-tree, the deformed
// key's tree, walks from nearby answers).
void BM_Metric(benchmark::State& state) {
  MeshTracker tracker(as_encoded());
  tracker.start_segment(frames()[0]);
  auto tracked = tracker.track(frames()[1]);
  if (!tracked.ok()) return state.SkipWithError("not tracked");
  auto q = SurfaceQuery::build(frames()[1]);
  for (auto _ : state) {
    if (state.range(0) == 0) benchmark::DoNotOptimize(measure_frame_error(frames()[1], **q, tracked->deformed));
    else benchmark::DoNotOptimize(tracker.measure(frames()[1], tracked->deformed));
  }
}

// Arg: TrackerOptions::fit_rounds (0: the pull step instead of the fit), so
// the difference of the two is the surface fit's cost.
void BM_TrackFrame(benchmark::State& state) {
  TrackerOptions options = as_encoded();
  options.fit_rounds = static_cast<int>(state.range(0));
  MeshTracker tracker(options);
  for (auto _ : state) {
    state.PauseTiming();
    tracker.start_segment(frames()[0]);
    state.ResumeTiming();
    benchmark::DoNotOptimize(tracker.track(frames()[1]));
  }
}

// --key-error's stages on a key (at the README's 0.00015): the
// simplification, the key measured against its frame, and a frame tracked
// onto the simplified key (against BM_TrackFrame/2 on the whole key).
constexpr double kBenchKeyError = 0.00015;

void BM_SimplifyKey(benchmark::State& state) {
  for (auto _ : state) benchmark::DoNotOptimize(simplify_key(frames()[0], kBenchKeyError));
}

void BM_KeyDistortion(benchmark::State& state) {
  const SimplifiedKey key = simplify_key(frames()[0], kBenchKeyError);
  MeshTracker tracker(as_encoded());
  tracker.start_segment(key.mesh, frames()[0].vertex_count());
  for (auto _ : state) benchmark::DoNotOptimize(tracker.key_distortion(frames()[0], key.source_vertices));
}

void BM_TrackFrameOnSimplifiedKey(benchmark::State& state) {
  const SimplifiedKey key = simplify_key(frames()[0], kBenchKeyError);
  MeshTracker tracker(as_encoded());
  for (auto _ : state) {
    state.PauseTiming();
    tracker.start_segment(key.mesh, frames()[0].vertex_count());
    state.ResumeTiming();
    benchmark::DoNotOptimize(tracker.track(frames()[1]));
  }
}

void BM_CodeTrackedSegment(benchmark::State& state) {
  // A key and the next frames tracked onto it: what the codec gets.
  MeshTracker tracker(as_encoded());
  tracker.start_segment(frames()[0]);
  std::vector<Mesh> deformed = {frames()[0]};
  for (size_t f = 1; f < frames().size() && f < 5; ++f) {
    auto t = tracker.track(frames()[f]);
    if (!t.ok()) break;
    deformed.push_back(std::move(t->deformed));
  }
  std::vector<const Mesh*> seg;
  for (const Mesh& m : deformed) seg.push_back(&m);
  // Arg: 0 rounds every coordinate to its cell, 1 codes the tracked frames
  // along the surface as the encoder does (--tracked-lambda).
  const std::vector<PositionCoding> coding(seg.size(), state.range(0) ? PositionCoding::kOnSurface : PositionCoding::kExact);
  size_t bytes = 0;
  for (auto _ : state) {
    auto e = encode_segment(seg, CodecOptions{}, coding);
    bytes = e.ok() ? e->payload.size() : 0;
  }
  state.counters["frames/s"] = benchmark::Counter(double(seg.size()), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["bytes"] = double(bytes);
}

}  // namespace

BENCHMARK(BM_AabbBuild)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Correspondence)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NearbyClosestPoint)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_RegistrationSolve)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_NormalMatrixFactorization)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_Metric)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackFrame)->Arg(0)->Arg(1)->Arg(2)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SimplifyKey)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_KeyDistortion)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_TrackFrameOnSimplifiedKey)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_CodeTrackedSegment)->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
