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
