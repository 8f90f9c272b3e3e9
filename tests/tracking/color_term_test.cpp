// The key-frame decision's colour term (issue #5): frames that carry colours
// are also measured on colour, as ultron eval measures it, and a frame whose
// colours the deformed key cannot hold becomes a key.
#include <gtest/gtest.h>

#include <cmath>

#include "encoder/encode_logged.h"
#include "key_simplification.h"
#include "mesh/test_meshes.h"
#include "ultron/decoder.h"
#include "ultron/metrics.h"
#include "ultron/sample.h"
#include "ultron/tracking.h"

namespace ultron {
namespace {

// The varying sample, coloured as a function of position (each frame its
// own colours, as a capture's lighting would give): smooth at `frequency` 5,
// a pattern finer than the mesh's edges at 80.
Mesh painted(size_t frame, uint64_t seed, double frequency = 5) {
  SampleOptions o;
  o.kind = SampleKind::kVarying;
  o.detail = 0.3;
  o.remesh_seed = seed;
  Mesh m = make_sample_frame(o, frame);
  m.color_channels = 3;
  m.colors.resize(3 * m.vertex_count());
  for (size_t v = 0; v < m.vertex_count(); ++v)
    for (int c = 0; c < 3; ++c) {
      const double x = 127.5 + 120 * std::sin(frequency * m.positions[3 * v + c] + c);
      m.colors[3 * v + c] = static_cast<uint8_t>(std::lround(x));
    }
  return m;
}

double eval_color(const Mesh& reference, const Mesh& test) {
  auto e = measure_frame_error(reference, test);
  EXPECT_TRUE(e.ok() && e->color_rms.has_value());
  return e.ok() && e->color_rms ? *e->color_rms / kColorPeak : -1.0;
}

TEST(ColorTerm, TheColourDistortionIsWhatEvalMeasures) {
  const Mesh key = painted(2, 0), frame = painted(3, 1);
  MeshTracker tracker;
  tracker.start_segment(key);
  auto t = tracker.track(frame);
  ASSERT_TRUE(t.ok()) << t.status().message();
  ASSERT_TRUE(t->color_distortion.has_value());
  const double tracked = eval_color(frame, t->deformed);
  EXPECT_GT(tracked, 1e-4);  // resampled onto other vertices: not exact
  EXPECT_NEAR(*t->color_distortion, tracked, 1e-3 * tracked);
  ASSERT_TRUE(tracker.last_report().color_rms.has_value());
  EXPECT_DOUBLE_EQ(*tracker.last_report().color_rms / kColorPeak, *t->color_distortion);

  // A simplified key against its own frame: the colour detail it dropped.
  const SimplifiedKey simplified = simplify_key(frame, 2e-3);
  ASSERT_LT(simplified.mesh.vertex_count(), frame.vertex_count() / 2);
  tracker.start_segment(simplified.mesh, frame.vertex_count());
  auto own = tracker.key_distortion(frame, simplified.source_vertices);
  ASSERT_TRUE(own.ok()) << own.status().message();
  ASSERT_TRUE(own->color.has_value());
  const double simplified_color = eval_color(frame, simplified.mesh);
  EXPECT_GT(simplified_color, 1e-3);
  EXPECT_NEAR(*own->color, simplified_color, 1e-3 * simplified_color);

  // Frames without colours have no colour term.
  Mesh plain = frame;
  plain.color_channels = 0;
  plain.colors.clear();
  Mesh plain_key = key;
  plain_key.color_channels = 0;
  plain_key.colors.clear();
  tracker.start_segment(plain_key);
  auto untinted = tracker.track(plain);
  ASSERT_TRUE(untinted.ok()) << untinted.status().message();
  EXPECT_FALSE(untinted->color_distortion.has_value());
}

// Review: on a seam (coincident vertices of different colours) the
// tracker's searches read either side, so a frame measured on its own
// vertices came out 0.0745 (19 of 255) and became a key.
TEST(ColorTerm, ASeamedFrameMeasuresNothingOnItself) {
  const Mesh seamed = test::seamed_grid(16);
  MeshTracker tracker;
  tracker.start_segment(seamed);
  auto known = tracker.measure(seamed, seamed);
  ASSERT_TRUE(known.ok()) << known.status().message();
  ASSERT_TRUE(known->color_distortion.has_value());
  EXPECT_EQ(*known->color_distortion, 0.0);
  std::vector<uint32_t> kept(seamed.vertex_count());
  for (uint32_t v = 0; v < kept.size(); ++v) kept[v] = v;
  auto own = tracker.key_distortion(seamed, kept);
  ASSERT_TRUE(own.ok()) << own.status().message();
  EXPECT_EQ(own->color.value_or(-1), 0.0);
}

// Frame 2 carries a colour pattern finer than the key's vertices can hold
// (a tracked frame takes its colours from the frame's surface at its own
// vertices: new colours alone, even inverted ones, are held): its surface is
// tracked as well as its neighbours', so only the colour term can make it a key.
std::vector<Mesh> frames_with_fine_colours() {
  return {painted(0, 0), painted(1, 0), painted(2, 0, 80), painted(3, 0)};
}

TEST(ColorTerm, AFrameWithColourDetailTheKeyCannotHoldBecomesAKey) {
  const std::vector<Mesh> frames = frames_with_fine_colours();
  StreamEncoderOptions o;
  o.machine.tolerance = 3e-3;
  o.machine.color_tolerance = 0.05;
  MeshTracker tracker;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[1].role, FrameRole::kTracked) << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kKey) << log[2].reason;
  EXPECT_NE(log[2].reason.find("colour distortion"), std::string::npos) << log[2].reason;
  ASSERT_TRUE(log[2].distortion && log[2].color_distortion);
  EXPECT_LE(*log[2].distortion, 3e-3);
  EXPECT_GT(*log[2].color_distortion, 0.05);
  EXPECT_EQ(log[3].role, FrameRole::kTracked) << log[3].reason;

  // Decoded, each tracked frame holds the colour tolerance as eval measures
  // it (the grid's rounding moves where its colours are sampled a little).
  StreamingDecoder decoder;
  ASSERT_TRUE(decoder.feed(bytes->data(), bytes->size()).ok());
  for (size_t f = 0; f < frames.size(); ++f) {
    auto decoded = decoder.next_frame();
    ASSERT_TRUE(decoded.has_value()) << f;
    ASSERT_TRUE(decoded->mesh.has_colors()) << f;
    if (log[f].role == FrameRole::kTracked) {
      EXPECT_LE(eval_color(frames[f], decoded->mesh), 1.1 * 0.05) << f;
    }
  }
}

TEST(ColorTerm, WithoutAColourToleranceColoursAreNotHeld) {
  StreamEncoderOptions o;
  o.machine.tolerance = 3e-3;
  MeshTracker tracker;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames_with_fine_colours(), o, &tracker, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[2].role, FrameRole::kTracked) << log[2].reason;
  ASSERT_TRUE(log[2].color_distortion.has_value());  // measured all the same
  EXPECT_GT(*log[2].color_distortion, 0.05);
}

}  // namespace
}  // namespace ultron
