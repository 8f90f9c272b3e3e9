// From 1024 vertices a second thread follows the coding of each frame
// (position_predictor.h). Bad input stops a committed frame part-way: that
// must stop the second thread too (the frame it follows will never end),
// while a trial pass stopped part-way leaves the predictor as it was.
#include <gtest/gtest.h>

#include <cstdint>
#include <vector>

#include "../mesh/test_meshes.h"
#include "position_coder.h"
#include "position_predictor.h"
#include "traversal.h"

namespace ultron::codec {
namespace {

struct Segment {
  Mesh mesh = test::grid(40, 40);  // 1681 vertices
  Traversal tr = make_traversal(mesh.vertex_count(), mesh.triangles);
  // Frame t's grid values in traversal order: the grid drifting along x.
  std::vector<int32_t> frame(int t) const {
    std::vector<int32_t> v(3 * tr.size());
    for (size_t i = 0; i < tr.size(); ++i)
      for (int c = 0; c < 3; ++c)
        v[3 * i + c] = int32_t(mesh.positions[3 * size_t(tr.order[i]) + c] * 400.f) + 100 + (c == 0 ? 3 * t : 0);
    return v;
  }
};

// Codes frame t of `s` from its known values, stopping (INT32_MIN) at vertex
// `stop_at` when it is within the frame.
bool code(PositionPredictor& p, const Segment& s, int t, bool commit, size_t stop_at = SIZE_MAX) {
  const std::vector<int32_t> want = s.frame(t);
  std::vector<int32_t> out;
  return p.code_frame(
      default_params(), [&](size_t i, int c, const Prediction&) { return i == stop_at ? INT32_MIN : want[3 * i + c]; },
      &out, commit);
}

TEST(PositionPredictor, CommittedFrameStoppedPartWayStopsTheSecondThread) {
  const Segment s;
  ASSERT_GE(s.tr.size(), 1024u);
  for (size_t stop_at : {size_t(0), s.tr.size() / 2, s.tr.size() - 1}) {
    PositionPredictor p(s.tr, s.frame(0));
    ASSERT_TRUE(code(p, s, 1, true));
    ASSERT_TRUE(code(p, s, 2, true));
    EXPECT_FALSE(code(p, s, 3, true, stop_at));
    // Unusable from then on, trial or committed; and destroyed without
    // waiting for a frame that will never be finished (the test ends).
    EXPECT_FALSE(code(p, s, 3, false));
    EXPECT_FALSE(code(p, s, 3, true));
    EXPECT_EQ(p.frames_done(), 3u);
  }
}

TEST(PositionPredictor, TrialStoppedPartWayLeavesThePredictorAsItWas) {
  const Segment s;
  // The predictions of frames 1-3 coded straight, and with a trial of each
  // frame stopped half-way before it: the same.
  auto predictions = [&](bool with_stopped_trials) {
    PositionPredictor p(s.tr, s.frame(0));
    std::vector<int64_t> seen;
    for (int t = 1; t <= 3; ++t) {
      if (with_stopped_trials) {
        EXPECT_FALSE(code(p, s, t, false, s.tr.size() / 2));
      }
      const std::vector<int32_t> want = s.frame(t);
      std::vector<int32_t> out;
      EXPECT_TRUE(p.code_frame(
          default_params(),
          [&](size_t i, int c, const Prediction& pr) {
            seen.push_back(pr.value);
            return want[3 * i + c];
          },
          &out, true));
    }
    return seen;
  };
  const std::vector<int64_t> straight = predictions(false);
  EXPECT_EQ(straight.size(), 3 * 3 * s.tr.size());
  EXPECT_EQ(predictions(true), straight);
}

}  // namespace
}  // namespace ultron::codec
