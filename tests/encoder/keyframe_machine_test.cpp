// The key-frame machine decides from facts: every rule on its own.
#include <gtest/gtest.h>

#include <limits>

#include "ultron/keyframe_machine.h"

namespace ultron {
namespace {

FrameFacts same(double t) {
  FrameFacts f;
  f.time_seconds = t;
  f.same_connectivity = true;
  return f;
}

FrameFacts changed(double t, std::optional<double> distortion = std::nullopt) {
  FrameFacts f;
  f.time_seconds = t;
  f.distortion = distortion;
  return f;
}

TEST(KeyframeMachine, FirstFrameIsKeyAndSameConnectivityJoins) {
  KeyframeMachine m(MachineOptions{});
  Decision d = m.on_frame(same(0));
  EXPECT_EQ(d.role, FrameRole::kKey);
  EXPECT_FALSE(d.closes_previous);
  EXPECT_EQ(d.reason, "first frame");
  d = m.on_frame(same(1));
  EXPECT_EQ(d.role, FrameRole::kSameConnectivity);
  EXPECT_FALSE(d.closes_previous);
  EXPECT_EQ(m.open_length(), 2u);
}

TEST(KeyframeMachine, ConnectivityChangeStartsASegmentWithoutTolerance) {
  KeyframeMachine m(MachineOptions{});
  m.on_frame(same(0));
  Decision d = m.on_frame(changed(1, 0.0));
  EXPECT_EQ(d.role, FrameRole::kKey);
  EXPECT_TRUE(d.closes_previous);
  EXPECT_EQ(d.reason, "connectivity changed");
  EXPECT_EQ(m.open_length(), 1u);
}

TEST(KeyframeMachine, SegmentsCloseAtMaxFrames) {
  MachineOptions o;
  o.max_segment_frames = 3;
  KeyframeMachine m(o);
  std::vector<FrameRole> roles;
  for (int i = 0; i < 6; ++i) roles.push_back(m.on_frame(same(i)).role);
  EXPECT_FALSE(m.has_room(6));
  roles.push_back(m.on_frame(same(6)).role);
  EXPECT_EQ(roles, (std::vector<FrameRole>{FrameRole::kKey, FrameRole::kSameConnectivity, FrameRole::kSameConnectivity,
                                           FrameRole::kKey, FrameRole::kSameConnectivity, FrameRole::kSameConnectivity,
                                           FrameRole::kKey}));
  EXPECT_TRUE(m.has_room(7));
}

TEST(KeyframeMachine, SegmentsCloseAtMaxSeconds) {
  MachineOptions o;
  o.max_segment_frames = 1000;
  o.max_segment_seconds = 1.0;
  KeyframeMachine m(o);
  m.on_frame(same(0.0));
  EXPECT_EQ(m.on_frame(same(0.5)).role, FrameRole::kSameConnectivity);
  EXPECT_EQ(m.on_frame(same(0.99)).role, FrameRole::kSameConnectivity);
  Decision d = m.on_frame(same(1.0));
  EXPECT_EQ(d.role, FrameRole::kKey);
  EXPECT_NE(d.reason.find("duration"), std::string::npos);
}

TEST(KeyframeMachine, ToleranceDecidesTrackedFrames) {
  MachineOptions o;
  o.tolerance = 0.01;
  KeyframeMachine m(o);
  m.on_frame(same(0));
  Decision d = m.on_frame(changed(1, 0.004));
  EXPECT_EQ(d.role, FrameRole::kTracked);
  EXPECT_NE(d.reason.find("within tolerance"), std::string::npos);
  d = m.on_frame(changed(2, 0.01));  // at the tolerance: accepted
  EXPECT_EQ(d.role, FrameRole::kTracked);
  d = m.on_frame(changed(3, 0.0100001));
  EXPECT_EQ(d.role, FrameRole::kKey);
  EXPECT_TRUE(d.closes_previous);
  EXPECT_NE(d.reason.find("over tolerance"), std::string::npos);
  d = m.on_frame(changed(4));  // not tracked: cannot be accepted
  EXPECT_EQ(d.role, FrameRole::kKey);
}

TEST(KeyframeMachine, NeverAcceptsAFrameOverTheTolerance) {
  MachineOptions o;
  o.tolerance = 1.0;
  o.max_segment_frames = 1000;
  KeyframeMachine m(o);
  m.on_frame(same(0));
  for (int i = 1; i < 200; ++i) {
    const double distortion = (i * 37 % 23) / 11.0;  // 0 .. 2
    const Decision d = m.on_frame(changed(i, distortion));
    if (distortion > 1.0) EXPECT_EQ(d.role, FrameRole::kKey) << distortion;
    else EXPECT_EQ(d.role, FrameRole::kTracked) << distortion;
  }
}

// Issue #5: a colour term beside the geometric one, when frames carry
// colours. A frame within the geometric tolerance but over the colour one is
// a key, and says which term it failed.
TEST(KeyframeMachine, NeverAcceptsAFrameOverTheColourTolerance) {
  MachineOptions o;
  o.tolerance = 1.0;
  o.color_tolerance = 0.5;
  o.max_segment_frames = 1000;
  KeyframeMachine m(o);
  m.on_frame(same(0));
  for (int i = 1; i < 100; ++i) {
    FrameFacts f = changed(i, 0.5);
    f.color_distortion = (i * 37 % 23) / 22.0;  // 0 .. 1
    const Decision d = m.on_frame(f);
    if (*f.color_distortion > 0.5) {
      EXPECT_EQ(d.role, FrameRole::kKey) << *f.color_distortion;
      EXPECT_NE(d.reason.find("colour distortion"), std::string::npos) << d.reason;
    } else {
      EXPECT_EQ(d.role, FrameRole::kTracked) << *f.color_distortion;
      EXPECT_NE(d.reason.find("colour"), std::string::npos) << d.reason;
    }
  }
  // Over both: the geometric term is named.
  FrameFacts both = changed(200, 2.0);
  both.color_distortion = 0.9;
  EXPECT_EQ(m.on_frame(both).reason, "distortion 2 over tolerance 1");
}

TEST(KeyframeMachine, AColourTermCountsOnlyWithItsTolerance) {
  MachineOptions o;
  o.tolerance = 1.0;
  KeyframeMachine m(o);
  m.on_frame(same(0));
  FrameFacts f = changed(1, 0.5);
  f.color_distortion = 0.99;
  const Decision d = m.on_frame(f);
  EXPECT_EQ(d.role, FrameRole::kTracked);
  EXPECT_EQ(d.reason, "tracked: distortion 0.5 within tolerance 1");
  // And a tolerance counts only for a measured colour term (frames without colours).
  o.color_tolerance = 0.1;
  EXPECT_TRUE(within_tolerance(o, Distortion{0.5, std::nullopt}));
  EXPECT_FALSE(within_tolerance(o, Distortion{0.5, 0.2}));
  EXPECT_FALSE(within_tolerance(o, Distortion{1.5, 0.0}));
}

TEST(KeyframeMachine, IncompatibleAttributesStartASegment) {
  KeyframeMachine m(MachineOptions{});
  m.on_frame(same(0));
  FrameFacts f = same(1);
  f.compatible = false;
  EXPECT_EQ(m.on_frame(f).role, FrameRole::kKey);
}

TEST(KeyframeMachine, FinishClosesTheOpenSegment) {
  KeyframeMachine m(MachineOptions{});
  EXPECT_FALSE(m.finish());
  m.on_frame(same(0));
  EXPECT_TRUE(m.finish());
  EXPECT_FALSE(m.open());
  // The next key says why it is one: not the first frame (QA).
  EXPECT_EQ(m.on_frame(same(1)).reason, "the previous segment was closed");
  MachineOptions two;
  two.max_segment_frames = 2;
  KeyframeMachine full(two);
  full.on_frame(same(0));
  full.on_frame(same(1));
  EXPECT_TRUE(full.finish());  // as the stream encoder does when the segment is full
  EXPECT_EQ(full.on_frame(same(2)).reason, "the previous segment was full (2 frames)");
}

TEST(KeyframeMachine, AnIllBehavedDeformationIsNamedNotInfinite) {
  MachineOptions o;
  o.tolerance = 0.001;
  KeyframeMachine m(o);
  m.on_frame(same(0));
  FrameFacts f = same(1);
  f.same_connectivity = false;
  f.distortion = std::numeric_limits<double>::infinity();
  const Decision d = m.on_frame(f);
  EXPECT_EQ(d.role, FrameRole::kKey);
  EXPECT_EQ(d.reason, "the deformation folded or collapsed more triangles than allowed");
}

}  // namespace
}  // namespace ultron
