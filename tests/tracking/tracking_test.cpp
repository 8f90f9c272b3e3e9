// The Ultron method on the built-in sample: registration follows a known
// deformation, a re-meshed copy is tracked, a topology change makes a key
// frame, and the whole path is deterministic; with ../shared/data, the
// registration's frame pairs follow a fast part of a real sequence.
#include <gtest/gtest.h>

#include <sys/stat.h>

#include <cmath>
#include <cstdio>
#include <string>

#include "encoder/encode_logged.h"
#include "key_simplification.h"
#include "ultron/decoder.h"
#include "ultron/frame_source.h"
#include "ultron/metrics.h"
#include "ultron/sample.h"
#include "ultron/stream_encoder.h"
#include "ultron/tracking.h"

namespace ultron {
namespace {

Mesh sample(SampleKind kind, size_t frame, double detail, uint64_t seed = 0) {
  SampleOptions o;
  o.kind = kind;
  o.detail = detail;
  o.remesh_seed = seed;
  return make_sample_frame(o, frame);
}

TEST(Tracking, RegistrationRecoversAKnownSmoothDeformation) {
  // The constant sample's frames are one mesh moved smoothly: vertex i of
  // frame 1 is where vertex i of frame 0 went. Tracking frame 0 onto frame 1
  // (given only as a surface) must put the vertices near their true places.
  const Mesh key = sample(SampleKind::kConstant, 0, 0.3), target = sample(SampleKind::kConstant, 1, 0.3);
  MeshTracker tracker;
  tracker.start_segment(key);
  auto t = tracker.track(target);
  ASSERT_TRUE(t.ok()) << t.status().message();
  const double diag = compute_bounds(target).diagonal();
  double before = 0, after = 0;
  for (size_t i = 0; i < key.positions.size(); ++i) {
    before += std::pow(double(key.positions[i]) - target.positions[i], 2);
    after += std::pow(double(t->deformed.positions[i]) - target.positions[i], 2);
  }
  const size_t n = key.vertex_count();
  before = std::sqrt(before / n);
  after = std::sqrt(after / n);
  // The curling arms are thin and fast; vertices may also slide along the
  // surface (the metric does not care), so the bound is loose on vertices
  // and tight on the surface.
  EXPECT_LT(after, 0.4 * before) << "vertex RMS before " << before << ", after " << after;
  EXPECT_LT(after, 0.01 * diag);
  EXPECT_LT(t->distortion, 1.5e-3);  // RMS under 0.15% of the diagonal: PSNR over 56 dB
  EXPECT_EQ(tracker.last_report().bad_triangles, 0u);
}

// The tolerance is relative to the frame's size, so the units must not
// matter: the same capture in millimetres had twice the key frames (QA; the
// registration's damping mixed rotations, whose curvature grows with the
// square of the size, with translations). 7-10% apart at a thousand times
// or a thousandth of the size then, 0.2% now (held to 1%).
TEST(Tracking, TheSameFramesInOtherUnitsAreTrackedAlike) {
  const Mesh key = sample(SampleKind::kVarying, 0, 0.3, 7), target = sample(SampleKind::kVarying, 1, 0.3, 8);
  auto distortion_at = [&](double scale) {
    Mesh k = key, t = target;
    for (float& p : k.positions) p = static_cast<float>(p * scale);
    for (float& p : t.positions) p = static_cast<float>(p * scale);
    MeshTracker tracker;
    tracker.start_segment(k);
    auto tracked = tracker.track(t);
    EXPECT_TRUE(tracked.ok()) << tracked.status().message();
    return tracked.ok() ? tracked->distortion : -1.0;
  };
  const double at_one = distortion_at(1);
  ASSERT_GT(at_one, 0);
  for (double scale : {1000.0, 1024.0, 0.001})
    EXPECT_NEAR(distortion_at(scale), at_one, 0.01 * at_one) << "scale " << scale;
}

TEST(Tracking, ReMeshedCopyOfAFrameIsTrackedClosely) {
  // The same pose meshed on two different grids: no vertex in common.
  const Mesh key = sample(SampleKind::kVarying, 2, 0.3, 0), copy = sample(SampleKind::kVarying, 2, 0.3, 1);
  ASSERT_FALSE(same_connectivity(key, copy));
  MeshTracker tracker;
  tracker.start_segment(key);
  auto t = tracker.track(copy);
  ASSERT_TRUE(t.ok()) << t.status().message();
  auto e = measure_frame_error(copy, t->deformed);
  ASSERT_TRUE(e.ok());
  // Within a fraction of the meshing grid's cell (0.034 / sqrt(0.3) units).
  EXPECT_LT(e->rms, 0.01) << "PSNR " << e->psnr_db;
  EXPECT_GT(e->psnr_db, 45);
  EXPECT_NEAR(t->distortion, tracker.last_report().rms / compute_bounds(copy).diagonal(), 1e-12);
}

TEST(Tracking, TheDistortionIsWhatEvalMeasures) {
  // The key-frame decision takes ultron eval's metric on eval's samples
  // (vertices and area samples, one a triangle on average, both directions,
  // exactly with the default options): a tracked
  // frame, a frame at known positions and a simplified key against its own
  // frame each measure what measure_frame_error gives for the same meshes.
  // On vertices alone (every fifth frame vertex) the decision had come out
  // 1.5 times under eval on a capture. (The 0.999: eval measures the
  // deformed key's float positions from float queries, the tracker its
  // vertices as doubles.)
  const Mesh key = sample(SampleKind::kVarying, 2, 0.3, 0), frame = sample(SampleKind::kVarying, 3, 0.3, 1);
  auto eval_distortion = [](const Mesh& reference, const Mesh& test) {
    auto e = measure_frame_error(reference, test);
    EXPECT_TRUE(e.ok());
    return e.ok() ? e->rms / e->peak : -1.0;
  };
  MeshTracker tracker;
  tracker.start_segment(key);
  auto t = tracker.track(frame);
  ASSERT_TRUE(t.ok()) << t.status().message();
  const double tracked = eval_distortion(frame, t->deformed);
  EXPECT_GT(tracked, 1e-4);
  EXPECT_GE(t->distortion, 0.999 * tracked);
  EXPECT_LE(t->distortion, 1.01 * tracked);

  tracker.start_segment(key);
  auto known = tracker.measure(frame, t->deformed);
  ASSERT_TRUE(known.ok()) << known.status().message();
  EXPECT_GE(known->distortion, 0.999 * tracked);
  EXPECT_LE(known->distortion, 1.01 * tracked);

  const SimplifiedKey simplified = simplify_key(frame, 2e-3);
  ASSERT_LT(simplified.mesh.vertex_count(), frame.vertex_count() / 2);
  tracker.start_segment(simplified.mesh, frame.vertex_count());
  auto own = tracker.key_distortion(frame, simplified.source_vertices);
  ASSERT_TRUE(own.ok()) << own.status().message();
  const double simplified_error = eval_distortion(frame, simplified.mesh);
  EXPECT_GT(simplified_error, 1e-4);
  EXPECT_GE(own->geometry, 0.999 * simplified_error);
  EXPECT_LE(own->geometry, 1.01 * simplified_error);
  EXPECT_FALSE(own->color.has_value());  // no colours, no colour term
}

// A cube whose six faces are separate n x n grids, touching along the
// edges: a walk from one face cannot cross to the next.
Mesh cube_of_separate_faces(int n) {
  Mesh m;
  for (int axis = 0; axis < 3; ++axis)
    for (int side = 0; side < 2; ++side) {
      const uint32_t base = static_cast<uint32_t>(m.vertex_count());
      for (int j = 0; j <= n; ++j)
        for (int i = 0; i <= n; ++i) {
          float p[3];
          p[axis] = float(side);
          p[(axis + 1) % 3] = float(i) / n;
          p[(axis + 2) % 3] = float(j) / n;
          m.positions.insert(m.positions.end(), {p[0], p[1], p[2]});
        }
      for (int j = 0; j < n; ++j)
        for (int i = 0; i < n; ++i) {
          const uint32_t a = base + uint32_t(j * (n + 1) + i), b = a + 1, c = a + uint32_t(n + 1), d = c + 1;
          if (side) m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
          else m.triangles.insert(m.triangles.end(), {a, d, b, a, c, d});
        }
    }
  return m;
}

TEST(Tracking, PartsThatTouchMeasureNothingAgainstThemselves) {
  // Walks taken within a tenth of an edge had measured chicken-crossing
  // (41 touching parts) against itself at 1.35e-4 of its diagonal: the
  // metric is exact, a mesh against itself measures 0.
  const Mesh cube = cube_of_separate_faces(8);
  MeshTracker tracker;
  tracker.start_segment(cube);
  std::vector<uint32_t> kept(cube.vertex_count());
  for (uint32_t v = 0; v < kept.size(); ++v) kept[v] = v;
  auto own = tracker.key_distortion(cube, kept);
  ASSERT_TRUE(own.ok()) << own.status().message();
  EXPECT_EQ(own->geometry, 0.0);
  auto known = tracker.measure(cube, cube);
  ASSERT_TRUE(known.ok()) << known.status().message();
  EXPECT_EQ(known->distortion, 0.0);
  // Bounded under a threshold, exact over it: the bound is never under.
  const Mesh moved = [&] {
    Mesh m = cube;
    for (size_t i = 0; i < m.positions.size(); i += 3) m.positions[i] += 0.01f * std::sin(7.0f * m.positions[i + 1]);
    return m;
  }();
  TrackerOptions bounded;
  bounded.measure_exactly_over = 1.0;
  MeshTracker loose(bounded);
  loose.start_segment(cube);
  tracker.start_segment(cube);
  auto exact = tracker.measure(moved, cube), bound = loose.measure(moved, cube);
  ASSERT_TRUE(exact.ok() && bound.ok());
  EXPECT_GT(exact->distortion, 0.0);
  EXPECT_GE(bound->distortion, exact->distortion);
}

TEST(Tracking, SurfaceFitBeatsThePullOnAReMeshedCopy) {
  // Two triangulations of one pose: the fit balances both directions of
  // eval's metric, the pull only moves vertices half-way.
  const Mesh key = sample(SampleKind::kVarying, 2, 0.3, 0), copy = sample(SampleKind::kVarying, 2, 0.3, 1);
  double rms[2];
  size_t bad[2];
  for (int fit = 0; fit < 2; ++fit) {
    TrackerOptions options;
    options.fit_rounds = fit ? 2 : 0;
    MeshTracker tracker(options);
    tracker.start_segment(key);
    auto t = tracker.track(copy);
    ASSERT_TRUE(t.ok()) << t.status().message();
    bad[fit] = tracker.last_report().bad_triangles;
    auto e = measure_frame_error(copy, t->deformed);
    ASSERT_TRUE(e.ok());
    rms[fit] = e->rms;
  }
  EXPECT_LT(rms[1], 0.9 * rms[0]) << "pull " << rms[0] << ", fit " << rms[1];
  // The fit spoils no triangle the pull left intact.
  EXPECT_LE(bad[1], bad[0]);
}

// Frames of a sequence in ../shared/data; false when it is not there (the
// test skips), a test failure when it is there but does not read.
bool shared_frames(const std::string& sequence, std::initializer_list<int> numbers, std::vector<Mesh>* out) {
  const std::string dir = std::string(ULTRON_SHARED_DATA) + "/" + sequence + "/";
  std::vector<std::string> paths;
  for (int k : numbers) {
    char name[32];
    std::snprintf(name, sizeof name, "frame_%05d.ply", k);
    paths.push_back(dir + name);
  }
  struct stat st;
  for (const std::string& p : paths)
    if (::stat(p.c_str(), &st) != 0) return false;
  auto frames = open_frame_source(paths);
  EXPECT_TRUE(frames.ok()) << frames.status().message();
  if (!frames.ok()) return false;
  for (size_t i = 0; i < paths.size(); ++i) {
    auto f = (*frames)->next();
    EXPECT_TRUE(f.ok() && *f) << (f.ok() ? "no frame" : f.status().message());
    if (!f.ok() || !*f) return false;
    out->push_back(std::move((*f)->mesh));
  }
  return true;
}

TEST(Tracking, FramePairsFollowTheSwingingSkirtOfVlasicSamba) {
  // vlasic-samba-remeshed frame 35 to 36: the skirt's hem moves 9 cm (4% of
  // the diagonal) in one frame. The key's own closest points lose it; the
  // frame's points of the hem still find the key's copy of it.
  std::vector<Mesh> meshes;
  if (!shared_frames("vlasic-samba-remeshed", {35, 36}, &meshes)) GTEST_SKIP() << "no " << ULTRON_SHARED_DATA;
  double distortion[2];
  for (int pairs = 0; pairs < 2; ++pairs) {
    TrackerOptions options;
    options.frame_pairs = pairs;
    MeshTracker tracker(options);
    tracker.start_segment(meshes[0]);
    auto t = tracker.track(meshes[1]);
    ASSERT_TRUE(t.ok()) << t.status().message();
    distortion[pairs] = t->distortion;
  }
  // Measured: 0.000224 without, 0.000197 with (with 2000 key samples, before
  // max_samples became 4000: 0.000289 and 0.000219; the denser key samples
  // find more of the hem themselves).
  EXPECT_LT(distortion[1], 0.92 * distortion[0]) << "without " << distortion[0] << ", with " << distortion[1];
  EXPECT_LT(distortion[1], 0.00025);
}

TEST(Tracking, SimplifiedKeysGraphHasTheFramesResolution) {
  // A node per 50 of the frame's vertices, not of the key's (fewer when
  // simplified): against the key's own count, tvm-collision and
  // vlasic-samba-remeshed kept 2 and 3 key frames more.
  const Mesh frame = sample(SampleKind::kVarying, 0, 0.5), next = sample(SampleKind::kVarying, 1, 0.5);
  const SimplifiedKey key = simplify_key(frame, 1e-3);
  ASSERT_LT(key.mesh.vertex_count() * 2, frame.vertex_count());
  size_t nodes[2];
  for (int whole = 0; whole < 2; ++whole) {
    MeshTracker tracker;
    tracker.start_segment(key.mesh, whole ? frame.vertex_count() : key.mesh.vertex_count());
    ASSERT_TRUE(tracker.track(next).ok());
    nodes[whole] = tracker.last_report().graph_nodes;
  }
  EXPECT_GT(nodes[1], nodes[0] * 3 / 2);
}

TEST(Tracking, SimplifiedKeyOfTwoBallsIsRegistered) {
  // tvm-collision frame 0 to 1 (merged) with the key simplified as
  // --key-error 0.0001 does: its triangles are large against the gap
  // between the two balls, and the frame's points searched on the key
  // through the fans of its nearest vertices landed on the wrong triangles.
  // Measured before the walk that follows those searches: registration RMS
  // 0.0024 of the diagonal (the whole key, 0.00004); after, 0.00005.
  std::vector<Mesh> meshes;
  if (!shared_frames("tvm-collision", {0, 1}, &meshes)) GTEST_SKIP() << "no " << ULTRON_SHARED_DATA;
  for (Mesh& m : meshes) m = weld_coincident_vertices(m);
  const SimplifiedKey key = simplify_key(meshes[0], 1e-4);
  ASSERT_LT(key.mesh.vertex_count(), meshes[0].vertex_count() * 2 / 3);
  MeshTracker tracker;
  tracker.start_segment(key.mesh, meshes[0].vertex_count());
  auto t = tracker.track(meshes[1]);
  ASSERT_TRUE(t.ok()) << t.status().message();
  const double diagonal = compute_bounds(meshes[1]).diagonal();
  EXPECT_LT(tracker.last_report().registration_rms, 2e-4 * diagonal);
  EXPECT_LT(t->distortion, 1.5e-4);
}

TEST(Tracking, FlapsTheFrameLacksAreLaidOntoItWithinTheFoldBudget) {
  // tvm-basketball frame 0 to 4 (merged, as the encoder tracks them): a
  // hand's fingers and the cloth stand off the frame, which merged them. The
  // fit can lay them onto the frame only by folding their triangles; within
  // the tracker's budget of bad triangles it keeps those moves, with none
  // allowed it undoes them and the flaps stand.
  std::vector<Mesh> meshes;
  if (!shared_frames("tvm-basketball", {0, 4}, &meshes)) GTEST_SKIP() << "no " << ULTRON_SHARED_DATA;
  for (Mesh& m : meshes) m = weld_coincident_vertices(m);
  double distortion[2];
  TrackingReport report[2];
  for (int folding = 0; folding < 2; ++folding) {
    TrackerOptions options;
    if (!folding) options.max_bad_triangles = 0;
    MeshTracker tracker(options);
    tracker.start_segment(meshes[0]);
    auto t = tracker.track(meshes[1]);
    ASSERT_TRUE(t.ok()) << t.status().message();
    distortion[folding] = t->distortion;
    report[folding] = tracker.last_report();
  }
  // Measured: distortion 0.000322 -> 0.000220, the key's vertices to the
  // frame 0.00673 -> 0.00454 (RMS), with 51 bad triangles of 39419.
  EXPECT_EQ(report[0].bad_triangles, 0u);
  EXPECT_GT(report[1].bad_triangles, 0u);
  EXPECT_LE(double(report[1].bad_triangles), TrackerOptions{}.max_bad_triangles * meshes[0].triangle_count());
  EXPECT_LT(report[1].to_frame_rms, 0.8 * report[0].to_frame_rms)
      << "to the frame: " << report[0].to_frame_rms << " without, " << report[1].to_frame_rms << " with";
  EXPECT_LT(distortion[1], 0.8 * distortion[0]) << "without " << distortion[0] << ", with " << distortion[1];
  EXPECT_LT(distortion[1], 0.00025);
}

// Two separate balls: another topology than the one-piece creature.
Mesh two_balls() {
  Mesh m;
  const int rings = 16, around = 24;
  for (int ball = 0; ball < 2; ++ball) {
    const double cx = ball ? 0.5 : -0.5;
    const uint32_t base = static_cast<uint32_t>(m.vertex_count());
    for (int r = 1; r < rings; ++r) {
      const double th = M_PI * r / rings;
      for (int a = 0; a < around; ++a) {
        const double ph = 2 * M_PI * a / around;
        m.positions.insert(m.positions.end(), {float(cx + 0.3 * std::sin(th) * std::cos(ph)), float(0.3 * std::cos(th)),
                                               float(0.3 * std::sin(th) * std::sin(ph))});
      }
    }
    const uint32_t north = static_cast<uint32_t>(m.vertex_count()), south = north + 1;
    m.positions.insert(m.positions.end(), {float(cx), 0.3f, 0.f, float(cx), -0.3f, 0.f});
    auto v = [&](int r, int a) { return base + static_cast<uint32_t>((r - 1) * around + (a % around)); };
    for (int a = 0; a < around; ++a) {
      m.triangles.insert(m.triangles.end(), {north, v(1, a + 1), v(1, a)});
      m.triangles.insert(m.triangles.end(), {south, v(rings - 1, a), v(rings - 1, a + 1)});
      for (int r = 1; r + 1 < rings; ++r)
        m.triangles.insert(m.triangles.end(), {v(r, a), v(r, a + 1), v(r + 1, a + 1), v(r, a), v(r + 1, a + 1), v(r + 1, a)});
    }
  }
  return m;
}

TEST(Tracking, TopologyChangeForcesAKeyFrame) {
  // Frames 0-1: the creature re-meshed (tracked); frame 2: two separate
  // balls, which no deformation of the one-piece creature can become.
  std::vector<Mesh> frames = {sample(SampleKind::kVarying, 0, 0.3), sample(SampleKind::kVarying, 1, 0.3), two_balls()};
  StreamEncoderOptions o;
  o.machine.tolerance = 3e-3;
  MeshTracker tracker;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].role, FrameRole::kKey);
  EXPECT_EQ(log[1].role, FrameRole::kTracked) << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kKey) << log[2].reason;
  ASSERT_TRUE(log[2].distortion.has_value());
  EXPECT_GT(*log[2].distortion, 3e-3);
  auto file = UltReader::open_bytes(*bytes, {}, OpenMode::kFast);
  ASSERT_TRUE(file.ok()) << file.status().message();
  EXPECT_EQ((*file)->segments().size(), 2u);
}

// Frames 0-2 of the varying sample, and their encode as `ultron encode
// --tolerance` runs it (key frames simplified).
std::vector<Mesh> three_varying_frames() {
  return {sample(SampleKind::kVarying, 0, 0.3), sample(SampleKind::kVarying, 1, 0.3), sample(SampleKind::kVarying, 2, 0.3)};
}
Result<std::vector<uint8_t>> encode_simplifying(const std::vector<Mesh>& frames, std::vector<DecisionRecord>* log) {
  StreamEncoderOptions o;
  o.machine.tolerance = 3e-3;
  o.key_error = 1.5e-3;
  MeshTracker tracker;
  return test::encode_logged(frames, o, &tracker, log);
}

// QA: a frame whose corners all lie on one line (every triangle without
// area) stopped the encode with --tolerance ("mesh has no non-degenerate
// triangle"), first frame or later; without a tolerance it is coded as it
// is. It is now a key coded as it is, untracked, and nothing is tracked
// onto it; the frames around it are coded as usual (key-frame simplification
// on, as `ultron encode --tolerance` runs).
TEST(Tracking, AFrameOfCollinearCornersIsAKeyAndTheEncodeGoesOn) {
  for (size_t flat_at : {0, 1}) {
    std::vector<Mesh> frames = three_varying_frames();
    Mesh& line = frames[flat_at];
    for (size_t v = 0; v < line.vertex_count(); ++v) line.positions[3 * v + 1] = line.positions[3 * v + 2] = 0;
    ASSERT_FALSE(has_area(line));
    ASSERT_TRUE(has_area(frames[2]));
    std::vector<DecisionRecord> log;
    auto bytes = encode_simplifying(frames, &log);
    ASSERT_TRUE(bytes.ok()) << flat_at << ": " << bytes.status().message();
    ASSERT_EQ(log.size(), 3u);
    for (size_t f = 0; f <= flat_at + 1; ++f) EXPECT_EQ(log[f].role, FrameRole::kKey) << f << ": " << log[f].reason;
    StreamingDecoder d;
    ASSERT_TRUE(d.feed(bytes->data(), bytes->size()).ok());
    ASSERT_TRUE(d.finish().ok());
    std::vector<DecodedFrame> decoded;
    while (auto f = d.next_frame()) decoded.push_back(std::move(*f));
    ASSERT_EQ(decoded.size(), 3u) << flat_at;
    EXPECT_EQ(decoded[flat_at].mesh.triangle_count(), line.triangle_count()) << flat_at;
  }
}

// QA: a third of a frame's triangles fanned out to one stray vertex (a
// broken reconstruction) put every closest-point search among hundreds of
// overlapping triangles: 12 s to encode a 10k-vertex frame. Such a frame
// (triangle_box_overlap) is now coded as it is, untracked, and nothing is
// tracked onto it.
TEST(Tracking, AFrameOfOverlappingTrianglesIsAnUntrackedKey) {
  std::vector<Mesh> frames = three_varying_frames();
  Mesh& fanned = frames[1];
  const Bounds box = compute_bounds(fanned);
  const uint32_t stray = static_cast<uint32_t>(fanned.vertex_count());
  for (int k = 0; k < 3; ++k) fanned.positions.push_back(static_cast<float>(box.min[k]));
  const size_t triangles = fanned.triangle_count();
  for (size_t t = 0; t < triangles; t += 3)
    for (uint32_t c : {fanned.triangles[3 * t], fanned.triangles[3 * t + 1], stray}) fanned.triangles.push_back(c);
  ASSERT_GT(triangle_box_overlap(fanned), 32.0);
  ASSERT_LT(triangle_box_overlap(frames[0]), 32.0);
  std::vector<DecisionRecord> log;
  auto bytes = encode_simplifying(frames, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 3u);
  for (size_t f = 0; f < 3; ++f) EXPECT_EQ(log[f].role, FrameRole::kKey) << f << ": " << log[f].reason;
  EXPECT_FALSE(log[1].distortion.has_value()) << "frame 1 was tracked: " << log[1].reason;
  EXPECT_FALSE(log[2].distortion.has_value()) << "frame 2 was tracked onto the fanned key: " << log[2].reason;
}

std::vector<uint8_t> encode_varying(double tolerance, std::vector<DecisionRecord>* log) {
  StreamEncoderOptions o;
  o.machine.tolerance = tolerance;
  MeshTracker tracker;
  std::vector<Mesh> frames;
  for (size_t i = 0; i < 4; ++i) frames.push_back(sample(SampleKind::kVarying, i, 0.25));
  auto bytes = test::encode_logged(frames, o, &tracker, log);
  EXPECT_TRUE(bytes.ok()) << bytes.status().message();
  return bytes.ok() ? *bytes : std::vector<uint8_t>();
}

TEST(Tracking, EncoderTracksVaryingFramesAndIsDeterministic) {
  std::vector<DecisionRecord> a, b;
  std::vector<uint8_t> first = encode_varying(2e-3, &a), second = encode_varying(2e-3, &b);
  EXPECT_EQ(first, second);
  size_t tracked = 0;
  for (const DecisionRecord& r : a) {
    if (r.role == FrameRole::kTracked) {
      ++tracked;
      EXPECT_LE(*r.distortion, 2e-3);
    }
  }
  EXPECT_GE(tracked, 1u);
  // Decodes, with the key's connectivity for the tracked frames.
  auto reader = UltReader::open_bytes(first);
  ASSERT_TRUE(reader.ok());
  EXPECT_EQ((*reader)->total_frames(), 4u);
  EXPECT_LT((*reader)->segments().size(), 4u);
}

// Every frame of a .ult, decoded.
std::vector<Mesh> decode_all(const std::vector<uint8_t>& bytes) {
  StreamingDecoder decoder;
  EXPECT_TRUE(decoder.feed(bytes.data(), bytes.size()).ok());
  std::vector<Mesh> out;
  while (auto frame = decoder.next_frame()) out.push_back(std::move(frame->mesh));
  return out;
}

// Eval's RMS of each decoded frame against its input, over the input's
// diagonal, less the grid's rounding (half a step of 10 bits over the box).
std::vector<double> decoded_errors(const std::vector<Mesh>& input, const std::vector<Mesh>& decoded) {
  std::vector<double> out;
  for (size_t f = 0; f < input.size() && f < decoded.size(); ++f) {
    auto e = measure_frame_error(input[f], decoded[f]);
    EXPECT_TRUE(e.ok());
    const Bounds b = compute_bounds(input[f]);
    out.push_back(e.ok() ? (e->rms - std::sqrt(3.0) * 0.5 * b.max_extent() / 1023) / b.diagonal() : HUGE_VAL);
  }
  return out;
}

// Four frames of the varying sample, keys simplified (5e-4) within a 2e-3
// tolerance.
constexpr double kSimplifiedTolerance = 2e-3;
std::vector<Mesh> four_varying_frames() {
  std::vector<Mesh> frames;
  for (size_t i = 0; i < 4; ++i) frames.push_back(sample(SampleKind::kVarying, i, 0.25));
  return frames;
}
StreamEncoderOptions simplified_keys() {
  StreamEncoderOptions o;
  o.machine.tolerance = kSimplifiedTolerance;
  o.key_error = 5e-4;
  return o;
}

TEST(Tracking, SimplifiedKeysAreTrackedWithinTheTolerance) {
  // --key-error: the key is coded and tracked on fewer of its vertices; the
  // tracked frames still meet the tolerance against the real frames, for
  // fewer bytes than whole keys.
  const double tolerance = kSimplifiedTolerance;
  const std::vector<Mesh> frames = four_varying_frames();
  const StreamEncoderOptions o = simplified_keys();
  MeshTracker tracker;
  std::vector<DecisionRecord> log, whole_log;
  auto bytes = test::encode_logged(frames, o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  const std::vector<uint8_t> whole = encode_varying(tolerance, &whole_log);
  EXPECT_LT(bytes->size(), whole.size());
  ASSERT_EQ(log.size(), frames.size());
  EXPECT_NE(log[0].reason.find("simplified to"), std::string::npos) << log[0].reason;
  const std::vector<Mesh> decoded = decode_all(*bytes);
  ASSERT_EQ(decoded.size(), frames.size());
  EXPECT_LT(decoded[0].vertex_count(), weld_coincident_vertices(frames[0]).vertex_count() * 3 / 4);
  const std::vector<double> errors = decoded_errors(frames, decoded);
  size_t tracked = 0;
  for (size_t f = 0; f < log.size(); ++f) {
    if (log[f].role != FrameRole::kTracked) continue;
    ++tracked;
    EXPECT_EQ(decoded[f].triangles, decoded[f - 1].triangles);
    EXPECT_LT(errors[f], tolerance) << f;
  }
  EXPECT_GE(tracked, 2u);
}

TEST(Tracking, TheBoundBeforeTheExactMetricChangesNoDecision) {
  // measure_exactly_over at the tolerance (what ultron encode passes):
  // decisions compare with the tolerance, exact wherever a bound is over
  // it, so the bytes are those of an always exact metric.
  const double tolerance = kSimplifiedTolerance;
  const std::vector<Mesh> frames = four_varying_frames();
  const StreamEncoderOptions o = simplified_keys();
  TrackerOptions bounded;
  bounded.measure_exactly_over = tolerance;
  MeshTracker exact_tracker, bounded_tracker(bounded);
  std::vector<DecisionRecord> exact_log, bounded_log;
  auto exact = test::encode_logged(frames, o, &exact_tracker, &exact_log);
  auto with_bound = test::encode_logged(frames, o, &bounded_tracker, &bounded_log);
  ASSERT_TRUE(exact.ok() && with_bound.ok());
  EXPECT_EQ(*exact, *with_bound);
  ASSERT_EQ(exact_log.size(), bounded_log.size());
  size_t tracked = 0;
  for (size_t f = 0; f < exact_log.size(); ++f) {
    EXPECT_EQ(exact_log[f].role, bounded_log[f].role) << f;
    if (exact_log[f].role != FrameRole::kTracked) continue;
    ++tracked;
    EXPECT_GE(bounded_log[f].distortion, exact_log[f].distortion) << f;
  }
  EXPECT_GE(tracked, 1u);
}

TEST(Tracking, FramesOfASimplifiedKeysConnectivityAreMeasured) {
  // Constant connectivity with --key-error: later frames are the key's kept
  // vertices at once (no registration), and are held to the tolerance.
  std::vector<Mesh> frames;
  for (size_t i = 0; i < 12; ++i) frames.push_back(sample(SampleKind::kConstant, i, 0.3));
  StreamEncoderOptions o;
  o.machine.max_segment_frames = 6;
  o.machine.tolerance = 1e-3;
  o.key_error = 1e-3;
  MeshTracker tracker;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), frames.size());
  size_t measured = 0;
  for (const DecisionRecord& r : log) {
    if (r.role != FrameRole::kTracked) continue;
    ++measured;
    EXPECT_EQ(r.registration_iterations, 0) << r.frame;
  }
  // The kept vertices' surface drifts from the frame's as the creature
  // moves (0.00046 to 0.00114 of the diagonal over a segment): some frames
  // are measured over the tolerance and start a key.
  EXPECT_GE(measured, 6u);
  size_t over = 0;
  for (const DecisionRecord& r : log) over += r.reason.find("over tolerance") != std::string::npos;
  EXPECT_GE(over, 1u);
  const std::vector<Mesh> decoded = decode_all(*bytes);
  ASSERT_EQ(decoded.size(), frames.size());
  EXPECT_LT(decoded[1].vertex_count(), frames[1].vertex_count() * 7 / 10);
  const std::vector<double> errors = decoded_errors(frames, decoded);
  for (size_t f = 0; f < frames.size(); ++f) {
    if (log[f].role != FrameRole::kTracked) continue;
    EXPECT_LT(errors[f], *o.machine.tolerance) << f;
  }
}

TEST(Tracking, AKeyOverTheToleranceIsSimplifiedLess) {
  // --key-error far past the tolerance: the key measures over it against
  // its own frame, so the bound is halved until it does not (or the key is
  // whole); the log says so, and the decoded key is within the tolerance.
  std::vector<Mesh> frames = {sample(SampleKind::kVarying, 0, 0.4), sample(SampleKind::kVarying, 1, 0.4)};
  StreamEncoderOptions o;
  o.machine.tolerance = 5e-4;
  o.key_error = 0.004;
  MeshTracker tracker;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 2u);
  EXPECT_NE(log[0].reason.find("bound lowered"), std::string::npos) << log[0].reason;
  const std::vector<Mesh> decoded = decode_all(*bytes);
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_LT(decoded[0].vertex_count(), weld_coincident_vertices(frames[0]).vertex_count());
  const std::vector<double> errors = decoded_errors(frames, decoded);
  EXPECT_LT(errors[0], *o.machine.tolerance);
}

// A 60 x 60 sheet, flat in frame 0, bent ever more after.
Mesh bent_sheet(double bend) {
  Mesh m;
  const int n = 60;
  for (int j = 0; j < n; ++j)
    for (int i = 0; i < n; ++i) {
      const double x = i / double(n - 1), y = j / double(n - 1);
      m.positions.insert(m.positions.end(), {float(x), float(y), float(bend * std::sin(3 * x) * y)});
    }
  for (int j = 0; j + 1 < n; ++j)
    for (int i = 0; i + 1 < n; ++i) {
      const uint32_t a = uint32_t(j * n + i), b = a + 1, c = a + uint32_t(n), d = c + 1;
      m.triangles.insert(m.triangles.end(), {a, b, d, a, d, c});
    }
  return m;
}

// The sheet at each bend, encoded with its key simplified (3e-4 tolerance,
// 1e-3 key error).
constexpr double kSheetTolerance = 3e-4, kSheetKeyError = 1e-3;
Result<std::vector<uint8_t>> encode_sheets(const std::vector<Mesh>& frames, std::vector<DecisionRecord>* log) {
  StreamEncoderOptions o;
  o.machine.tolerance = kSheetTolerance;
  o.key_error = kSheetKeyError;
  MeshTracker tracker;
  return test::encode_logged(frames, o, &tracker, log);
}

TEST(Tracking, AFlatKeyCannotStandForTheSheetBent) {
  // The flat sheet's key keeps a handful of vertices; the bent frames on
  // those vertices are far from their own surface (frame 1 measures 0.026
  // of the diagonal), so the key is coded whole and they join it exactly.
  std::vector<Mesh> frames;
  for (double bend : {0.0, 0.1, 0.2, 0.3}) frames.push_back(bent_sheet(bend));
  std::vector<DecisionRecord> log;
  auto bytes = encode_sheets(frames, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_NE(log[0].reason.find("simplified to"), std::string::npos) << log[0].reason;
  EXPECT_EQ(log[1].role, FrameRole::kSameConnectivity) << log[1].reason;
  const std::string said = "coded whole: on its simplified key ";
  const size_t at = log[1].reason.find(said);
  ASSERT_NE(at, std::string::npos) << log[1].reason;
  EXPECT_GT(std::stod(log[1].reason.substr(at + said.size())), 10 * kSheetTolerance) << log[1].reason;
  for (size_t f = 2; f < frames.size(); ++f) EXPECT_EQ(log[f].role, FrameRole::kSameConnectivity) << f;
  const std::vector<Mesh> decoded = decode_all(*bytes);
  ASSERT_EQ(decoded.size(), frames.size());
  EXPECT_EQ(decoded[0].vertex_count(), frames[0].vertex_count());
  const std::vector<double> errors = decoded_errors(frames, decoded);
  for (size_t f = 0; f < frames.size(); ++f) EXPECT_LT(errors[f], kSheetKeyError) << f;
}

TEST(Tracking, ASheetBentLaterInTheSegmentBecomesAKey) {
  // The flat frame after the flat key measures within the tolerance on the
  // simplified key and joins it; the bent one after that is over it and,
  // past the frame after the key, is a key of its own (only that frame is
  // retried on the key whole).
  std::vector<Mesh> frames;
  for (double bend : {0.0, 0.0, 0.3}) frames.push_back(bent_sheet(bend));
  std::vector<DecisionRecord> log;
  auto bytes = encode_sheets(frames, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[1].role, FrameRole::kTracked) << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kKey) << log[2].reason;
  ASSERT_TRUE(log[2].distortion.has_value());
  EXPECT_GT(*log[2].distortion, 10 * kSheetTolerance);
  const std::vector<Mesh> decoded = decode_all(*bytes);
  ASSERT_EQ(decoded.size(), frames.size());
  EXPECT_LT(decoded[1].vertex_count(), frames[1].vertex_count());
}

TEST(Tracking, TrackedFramesAreCodedAlongTheSurface) {
  // The default codes tracked frames on the surface (a neighbouring grid
  // value where it saves bits and does not move the vertex across the
  // surface); --tracked-lambda 0 codes them exactly. Same decisions, fewer
  // bytes, and no farther from the real frames.
  std::vector<Mesh> frames;
  for (size_t i = 0; i < 4; ++i) frames.push_back(sample(SampleKind::kVarying, i, 0.25));
  auto encode = [&](double lambda, std::vector<DecisionRecord>* log) {
    StreamEncoderOptions o;
    o.machine.tolerance = 2e-3;
    o.codec.surface_lambda = lambda;
    MeshTracker tracker;
    auto bytes = test::encode_logged(frames, o, &tracker, log);
    EXPECT_TRUE(bytes.ok()) << bytes.status().message();
    return bytes.ok() ? *bytes : std::vector<uint8_t>();
  };
  std::vector<DecisionRecord> on_surface_log, exact_log;
  const std::vector<uint8_t> on_surface = encode(CodecOptions{}.surface_lambda, &on_surface_log);
  const std::vector<uint8_t> exact = encode(0, &exact_log);
  ASSERT_EQ(on_surface_log.size(), exact_log.size());
  size_t tracked = 0;
  for (size_t i = 0; i < exact_log.size(); ++i) {
    EXPECT_EQ(on_surface_log[i].role, exact_log[i].role);
    tracked += exact_log[i].role == FrameRole::kTracked;
  }
  ASSERT_GE(tracked, 1u);
  EXPECT_LT(on_surface.size(), exact.size());
  const std::vector<Mesh> a = decode_all(on_surface), b = decode_all(exact);
  ASSERT_EQ(a.size(), frames.size());
  ASSERT_EQ(b.size(), frames.size());
  for (size_t i = 0; i < frames.size(); ++i) {
    if (exact_log[i].role != FrameRole::kTracked) continue;
    auto ea = measure_frame_error(frames[i], a[i]), eb = measure_frame_error(frames[i], b[i]);
    ASSERT_TRUE(ea.ok() && eb.ok());
    // Measured: within 0.05 dB either way on this sample (the real captures
    // gain 0.05-0.5 dB, README); a vertex pushed across the surface by a
    // whole step would cost several dB.
    EXPECT_GT(ea->psnr_db, eb->psnr_db - 0.2) << "frame " << i;
  }
}

// `m` with the triangles right of its middle (x) on copies of the vertices
// they share with the left ones: a seam, as a capture's texture atlas leaves.
Mesh split_along_a_seam(const Mesh& m) {
  const Bounds b = compute_bounds(m);
  const double mid = 0.5 * (b.min[0] + b.max[0]);
  auto right = [&](size_t t) {
    double x = 0;
    for (int k = 0; k < 3; ++k) x += m.positions[3 * size_t(m.triangles[3 * t + k])];
    return x / 3 > mid;
  };
  std::vector<char> left_uses(m.vertex_count(), 0);
  for (size_t t = 0; t < m.triangle_count(); ++t)
    if (!right(t))
      for (int k = 0; k < 3; ++k) left_uses[m.triangles[3 * t + k]] = 1;
  Mesh out = m;
  std::vector<uint32_t> copy(m.vertex_count(), UINT32_MAX);
  for (size_t t = 0; t < m.triangle_count(); ++t) {
    if (!right(t)) continue;
    for (int k = 0; k < 3; ++k) {
      uint32_t& v = out.triangles[3 * t + k];
      if (!left_uses[v]) continue;
      if (copy[v] == UINT32_MAX) {
        copy[v] = static_cast<uint32_t>(out.vertex_count());
        out.positions.insert(out.positions.end(), m.positions.begin() + 3 * v, m.positions.begin() + 3 * v + 3);
      }
      v = copy[v];
    }
  }
  return out;
}

TEST(Tracking, SeamCopiesAreOneVertexWhileTracking) {
  // With a tolerance the encoder works on the surface: the seam's copies are
  // merged before anything else, so the split frames give the bytes of the
  // whole ones. Without, every vertex is kept (a later frame could move the
  // copies apart).
  std::vector<Mesh> whole, split;
  for (size_t i = 0; i < 2; ++i) {
    whole.push_back(sample(SampleKind::kVarying, i, 0.3));
    split.push_back(split_along_a_seam(whole.back()));
    ASSERT_GT(split.back().vertex_count(), whole.back().vertex_count() + 10);
  }
  auto encode = [](const std::vector<Mesh>& frames, bool track, std::vector<DecisionRecord>* log) {
    StreamEncoderOptions o;
    if (track) o.machine.tolerance = 3e-3;
    MeshTracker tracker;
    auto bytes = test::encode_logged(frames, o, track ? &tracker : nullptr, log);
    EXPECT_TRUE(bytes.ok()) << bytes.status().message();
    return bytes.ok() ? *bytes : std::vector<uint8_t>();
  };
  std::vector<DecisionRecord> log, unused;
  const std::vector<uint8_t> tracked_split = encode(split, true, &log);
  EXPECT_EQ(tracked_split, encode(whole, true, &unused));
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].role, FrameRole::kTracked) << log[1].reason;
  const std::vector<Mesh> decoded = decode_all(tracked_split);
  ASSERT_EQ(decoded.size(), 2u);
  for (const Mesh& d : decoded) EXPECT_EQ(d.vertex_count(), whole[0].vertex_count());

  const std::vector<Mesh> kept = decode_all(encode(split, false, &unused));
  ASSERT_EQ(kept.size(), 2u);
  for (size_t i = 0; i < 2; ++i) EXPECT_EQ(kept[i].vertex_count(), split[i].vertex_count());
}

TEST(Tracking, TightToleranceMakesEveryFrameAKey) {
  std::vector<DecisionRecord> log;
  encode_varying(1e-7, &log);
  for (const DecisionRecord& r : log) {
    EXPECT_EQ(r.role, FrameRole::kKey) << r.reason;
    if (r.frame > 0) {
      EXPECT_GT(*r.distortion, 1e-7);
    }
  }
}

}  // namespace
}  // namespace ultron
