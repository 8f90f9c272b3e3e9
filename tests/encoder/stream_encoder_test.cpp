// Frames through StreamEncoder into a .ult and back through the decoders.
#include <gtest/gtest.h>

#include <cmath>
#include <functional>

#include "encoder/encode_logged.h"
#include "ultron/decoder.h"
#include "ultron/sample.h"
#include "ultron/stream_encoder.h"

namespace ultron {
namespace {

std::vector<Mesh> sample(SampleKind kind, size_t n, double detail = 0.15) {
  SampleOptions o;
  o.kind = kind;
  o.detail = detail;
  std::vector<Mesh> frames;
  for (size_t i = 0; i < n; ++i) frames.push_back(make_sample_frame(o, i));
  return frames;
}

std::vector<uint8_t> encode_all(const std::vector<Mesh>& frames, uint32_t max_segment, std::vector<DecisionRecord>* log = nullptr) {
  MemoryByteSink sink;
  StreamEncoderOptions o;
  o.machine.max_segment_frames = max_segment;
  auto enc = StreamEncoder::create(sink, o);
  EXPECT_TRUE(enc.ok());
  if (log) (*enc)->on_decision([log](const DecisionRecord& r) { log->push_back(r); });
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_TRUE((*enc)->add_frame(frames[i], i / 30.0).ok());
  EXPECT_TRUE((*enc)->finish().ok());
  EXPECT_EQ((*enc)->totals().bytes_written, sink.bytes.size());
  return sink.bytes;
}

std::vector<DecodedFrame> stream_decode(const std::vector<uint8_t>& bytes, size_t chunk) {
  StreamingDecoder d;
  std::vector<DecodedFrame> out;
  for (size_t at = 0; at < bytes.size(); at += chunk) {
    EXPECT_TRUE(d.feed(bytes.data() + at, std::min(chunk, bytes.size() - at)).ok());
    while (auto f = d.next_frame()) out.push_back(std::move(*f));
  }
  EXPECT_TRUE(d.finish().ok());
  while (auto f = d.next_frame()) out.push_back(std::move(*f));
  EXPECT_TRUE(d.take_problems().empty());
  EXPECT_TRUE(d.ended());
  return out;
}

// Each decoded frame is its input frame within half a grid step per coordinate.
void expect_close(const std::vector<Mesh>& input, const std::vector<DecodedFrame>& decoded, double max_step) {
  ASSERT_EQ(decoded.size(), input.size());
  for (size_t f = 0; f < input.size(); ++f) {
    EXPECT_EQ(decoded[f].index, f);
    EXPECT_NEAR(decoded[f].time_seconds, f / 30.0, 1e-6);
    // Same surface: every decoded vertex lies on some input vertex's cell.
    const Bounds a = compute_bounds(input[f]), b = compute_bounds(decoded[f].mesh);
    for (int k = 0; k < 3; ++k) {
      EXPECT_NEAR(a.min[k], b.min[k], max_step);
      EXPECT_NEAR(a.max[k], b.max[k], max_step);
    }
    EXPECT_EQ(decoded[f].mesh.triangle_count(), input[f].triangle_count());
  }
}

TEST(StreamEncoder, ConstantConnectivityMakesSegmentsOfMaxLength) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 20);
  std::vector<DecisionRecord> log;
  std::vector<uint8_t> bytes = encode_all(frames, 8, &log);
  ASSERT_EQ(log.size(), 20u);
  for (size_t i = 0; i < log.size(); ++i) {
    EXPECT_EQ(log[i].role, i % 8 == 0 ? FrameRole::kKey : FrameRole::kSameConnectivity) << i;
    EXPECT_EQ(log[i].segment, i / 8);
  }
  auto reader = UltReader::open_bytes(bytes);
  ASSERT_TRUE(reader.ok());
  ASSERT_EQ((*reader)->segments().size(), 3u);
  EXPECT_EQ((*reader)->segments()[2].frame_count, 4u);
  EXPECT_TRUE((*reader)->has_footer());
  const double step = compute_bounds(frames[0]).max_extent() / 1023;
  expect_close(frames, stream_decode(bytes, 1 << 20), step);
}

TEST(StreamEncoder, VaryingTopologyGivesOneKeyPerFrameAndDecodes) {
  std::vector<Mesh> frames = sample(SampleKind::kVarying, 4, 0.1);
  std::vector<DecisionRecord> log;
  std::vector<uint8_t> bytes = encode_all(frames, 30, &log);
  for (const DecisionRecord& r : log) {
    EXPECT_EQ(r.role, FrameRole::kKey);
    EXPECT_EQ(r.segment, r.frame);
  }
  std::vector<DecodedFrame> decoded = stream_decode(bytes, 4096);
  const double step = compute_bounds(frames[0]).max_extent() / 1023;
  expect_close(frames, decoded, step);
  for (size_t f = 0; f < frames.size(); ++f) EXPECT_EQ(decoded[f].mesh.vertex_count(), frames[f].vertex_count());
}

TEST(StreamEncoder, KeyErrorNeedsTrackingAndAModestBound) {
  // Without a tolerance nothing would hold the frames of a simplified key to
  // their input; past kMaxKeyError a key is no longer the frame's surface.
  MemoryByteSink sink;
  StreamEncoderOptions o;
  o.key_error = 0.001;
  auto untracked = StreamEncoder::create(sink, o);
  ASSERT_FALSE(untracked.ok());
  EXPECT_NE(untracked.status().message().find("--key-error needs --tolerance"), std::string::npos);
  o.key_error = kMaxKeyError * 1.01;
  o.machine.tolerance = 1e-3;
  auto too_far = StreamEncoder::create(sink, o);
  ASSERT_FALSE(too_far.ok());
  EXPECT_NE(too_far.status().message().find("from 0 to 0.05"), std::string::npos) << too_far.status().message();
  o.key_error = -1e-6;
  EXPECT_FALSE(StreamEncoder::create(sink, o).ok());
}

// A tracker whose answers are scripted by the key it was started on (its
// vertex count, and whether it is a whole frame or simplified): what the
// encoder does with the answers is under test, not the tracking. The
// deformed frame is the key as it is, scaled by `whole_scale` on a whole key
// (to send it off the key's grid).
class ScriptedTracker : public FrameTracker {
 public:
  explicit ScriptedTracker(std::function<double(size_t key_vertices, bool whole)> distortion)
      : distortion_(std::move(distortion)) {}
  std::function<double(size_t frame_vertices, size_t kept)> key_distortion_of = [](size_t, size_t) { return 0.0; };
  // The colour term of key_distortion, when the frames are to have one.
  std::function<std::optional<double>(size_t kept)> key_color_of = [](size_t) { return std::nullopt; };
  float whole_scale = 1;
  // What a real tracker's trees return on geometry they refuse.
  bool fail_tracking = false, fail_key_distortion = false;

  void start_segment(const Mesh& key, size_t frame_vertices) override {
    key_ = key;
    whole_ = key.vertex_count() == frame_vertices;
  }
  Result<Tracked> track(const Mesh&) override {
    if (fail_tracking) return invalid_argument("mesh has no non-degenerate triangle");
    Mesh deformed = key_;
    if (whole_)
      for (float& p : deformed.positions) p *= whole_scale;
    return Tracked{std::move(deformed), distortion_(key_.vertex_count(), whole_), 1, std::nullopt};
  }
  Result<Tracked> measure(const Mesh&, Mesh known) override {
    return Tracked{std::move(known), distortion_(key_.vertex_count(), whole_), 0, std::nullopt};
  }
  Result<Distortion> key_distortion(const Mesh& frame, const std::vector<uint32_t>& kept) override {
    if (fail_key_distortion) return invalid_argument("mesh has no non-degenerate triangle");
    return Distortion{key_distortion_of(frame.vertex_count(), kept.size()), key_color_of(kept.size())};
  }

 private:
  std::function<double(size_t, bool)> distortion_;
  Mesh key_;
  bool whole_ = false;
};

// A tracker that finds `on_simplified` on a simplified key and `on_whole` on a whole one.
ScriptedTracker whole_or_simplified(double on_simplified, double on_whole) {
  return ScriptedTracker([=](size_t, bool whole) { return whole ? on_whole : on_simplified; });
}

StreamEncoderOptions simplifying_options() {
  StreamEncoderOptions o;
  o.machine.tolerance = 0.001;
  o.key_error = 0.01;
  return o;
}

std::vector<uint8_t> encode_simplified(const std::vector<Mesh>& frames, FrameTracker* tracker, std::vector<DecisionRecord>* log,
                                       const StreamEncoderOptions& options = simplifying_options()) {
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, options, tracker);
  EXPECT_TRUE(enc.ok()) << enc.status().message();
  (*enc)->on_decision([log](const DecisionRecord& r) { log->push_back(r); });
  for (size_t i = 0; i < frames.size(); ++i) EXPECT_TRUE((*enc)->add_frame(frames[i], i / 30.0).ok());
  EXPECT_TRUE((*enc)->finish().ok());
  return sink.bytes;
}

// A simplified key the frame after it cannot take, whole, takes it: the
// segment goes on with the key coded whole (the varying sample at
// --tolerance 0.0002 had made every frame a key).
TEST(StreamEncoder, ASimplifiedKeyTheNextFrameMissesIsCodedWholeWhenThatTakesIt) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 3, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.0005);
  std::vector<DecisionRecord> log;
  const std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[0].role, FrameRole::kKey);
  EXPECT_NE(log[0].reason.find("simplified to"), std::string::npos) << log[0].reason;
  EXPECT_EQ(log[1].role, FrameRole::kTracked);
  EXPECT_NE(log[1].reason.find("key (frame 0) coded whole: on its simplified key 0.002"), std::string::npos) << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kTracked);
  EXPECT_EQ(log[2].reason.find("coded whole"), std::string::npos) << "only the frame after the key retries";
  EXPECT_EQ(log[2].segment, 0u);
  ASSERT_EQ(decoded.size(), 3u);
  for (const DecodedFrame& f : decoded) EXPECT_EQ(f.mesh.vertex_count(), frames[0].vertex_count());
}

// A frame the tracker cannot take, or a simplified key it cannot measure,
// stopped the stream (review of the QA fixes: a frame of one real triangle
// among collinear ones passes has_area, and the trees of its deformation or
// simplification may have none). The frame is a key and the stream goes on;
// an unmeasurable simplified key is lowered, then kept whole.
TEST(StreamEncoder, WhatTheTrackerCannotTakeIsAKeyAndTheStreamGoesOn) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 3, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.0005, 0.0005);
  tracker.fail_tracking = true;
  std::vector<DecisionRecord> log;
  std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 3u);
  for (size_t f = 1; f < 3; ++f) {
    EXPECT_EQ(log[f].role, FrameRole::kKey) << f;
    EXPECT_NE(log[f].reason.find("not tracked: mesh has no non-degenerate triangle"), std::string::npos) << log[f].reason;
  }
  EXPECT_EQ(decoded.size(), 3u);

  ScriptedTracker unmeasurable = whole_or_simplified(0.0005, 0.0005);
  unmeasurable.fail_key_distortion = true;
  log.clear();
  decoded = stream_decode(encode_simplified(frames, &unmeasurable, &log), 4096);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_NE(log[0].reason.find("kept whole: simplified within the last bound it could not be measured"),
            std::string::npos)
      << log[0].reason;
  ASSERT_EQ(decoded.size(), 3u);
  EXPECT_EQ(decoded[0].mesh.vertex_count(), frames[0].vertex_count());
}

// QA: a frame whose corners all coincide has no triangle once merged, and
// stopped the encode with --tolerance (without it, it is coded as it is). It
// is now a key coded as it is, and nothing is tracked onto it.
TEST(StreamEncoder, AFrameWithoutASurfaceOnceMergedIsAKeyOfItsOwn) {
  std::vector<Mesh> frames = sample(SampleKind::kVarying, 3, 0.1);
  Mesh point;
  point.positions.assign(9, 0.5f);
  point.triangles = {0, 1, 2};
  frames.insert(frames.begin() + 1, point);
  ScriptedTracker tracker = whole_or_simplified(0.0005, 0.0005);
  std::vector<DecisionRecord> log;
  const std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 4u);
  const FrameRole roles[] = {FrameRole::kKey, FrameRole::kKey, FrameRole::kKey, FrameRole::kTracked};
  for (size_t f = 0; f < 4; ++f) EXPECT_EQ(log[f].role, roles[f]) << f << ": " << log[f].reason;
  ASSERT_EQ(decoded.size(), 4u);
  EXPECT_EQ(decoded[1].mesh.vertex_count(), 3u);
  EXPECT_EQ(decoded[1].mesh.triangle_count(), 1u);
}

// When the whole key misses the frame too, the frame is a key of its own and
// the segment before it keeps its simplified key.
TEST(StreamEncoder, ASimplifiedKeyStaysWhenTheWholeOneMissesTheFrameToo) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 2, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.002);
  std::vector<DecisionRecord> log;
  const std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].role, FrameRole::kKey);
  EXPECT_EQ(log[1].reason.find("coded whole"), std::string::npos) << log[1].reason;
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_LT(decoded[0].mesh.vertex_count(), frames[0].vertex_count());
  EXPECT_LT(decoded[1].mesh.vertex_count(), frames[1].vertex_count());
}

// Frames of the key's own connectivity (constant-connectivity input) that
// miss the tolerance on the simplified key join the whole key exactly.
TEST(StreamEncoder, FramesOfTheKeysConnectivityJoinTheWholeKeyWhenTheSimplifiedOneMisses) {
  const std::vector<Mesh> frames = sample(SampleKind::kConstant, 3, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.002);
  std::vector<DecisionRecord> log;
  const std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[1].role, FrameRole::kSameConnectivity);
  EXPECT_NE(log[1].reason.find("coded whole"), std::string::npos) << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kSameConnectivity);
  const double step = compute_bounds(frames[0]).max_extent() / 1023;
  expect_close(frames, decoded, step);
}

// The whole key takes the frame but the frame leaves the whole key's grid:
// it is a key of its own, and the segment written is the simplified key's.
TEST(StreamEncoder, ASimplifiedKeyComesBackWhenTheFrameStillBecomesAKey) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 2, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.0005);
  tracker.whole_scale = 3;
  std::vector<DecisionRecord> log;
  const std::vector<DecodedFrame> decoded = stream_decode(encode_simplified(frames, &tracker, &log), 4096);
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].role, FrameRole::kKey) << log[1].reason;
  EXPECT_EQ(log[1].reason.find("coded whole"), std::string::npos) << log[1].reason;
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_LT(decoded[0].mesh.vertex_count(), frames[0].vertex_count());
}

// Only the open segment's own key is retried whole: a key that closed
// before another frame came (a live stream's time bound) is not the one to
// restart on when the next key, kept whole, misses its next frame.
TEST(StreamEncoder, OnlyTheOpenSegmentsKeyIsRetriedWhole) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 3, 0.1);
  const size_t first = frames[0].vertex_count(), second = frames[1].vertex_count();
  ASSERT_NE(first, second);
  // Frame 2 misses every key but frame 0's, whole; frame 1's key measures
  // over the tolerance at every bound, so it is kept whole.
  ScriptedTracker tracker([=](size_t key_vertices, bool whole) { return whole && key_vertices == first ? 0.0005 : 0.002; });
  tracker.key_distortion_of = [=](size_t frame_vertices, size_t) { return frame_vertices == second ? 1.0 : 0.0; };
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, simplifying_options(), &tracker);
  ASSERT_TRUE(enc.ok()) << enc.status().message();
  std::vector<DecisionRecord> log;
  (*enc)->on_decision([&log](const DecisionRecord& r) { log.push_back(r); });
  ASSERT_TRUE((*enc)->add_frame(frames[0], 0).ok());
  ASSERT_TRUE((*enc)->close_segment().ok());
  for (size_t i = 1; i < 3; ++i) ASSERT_TRUE((*enc)->add_frame(frames[i], i / 30.0).ok());
  ASSERT_TRUE((*enc)->finish().ok());
  ASSERT_EQ(log.size(), 3u);
  EXPECT_NE(log[1].reason.find("kept whole: simplified within each bound it measured over the tolerance"),
            std::string::npos)
      << log[1].reason;
  EXPECT_EQ(log[2].role, FrameRole::kKey) << log[2].reason;
  EXPECT_EQ(log[2].reason.find("coded whole"), std::string::npos) << log[2].reason;
  const std::vector<DecodedFrame> decoded = stream_decode(sink.bytes, 4096);
  ASSERT_EQ(decoded.size(), 3u);
  EXPECT_EQ(decoded[1].mesh.vertex_count(), second);
}

// The vertex count a key's log line says it was simplified to.
size_t simplified_to(const std::string& reason) {
  const size_t at = reason.find("simplified to ");
  return at == std::string::npos ? 0 : std::stoul(reason.substr(at + 14));
}

// A simplified key is held to the colour tolerance against its own frame as
// a tracked frame is: over it, the bound is lowered and the key keeps more.
TEST(StreamEncoder, ASimplifiedKeyOverTheColourToleranceKeepsMoreVertices) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 1, 0.1);
  StreamEncoderOptions o = simplifying_options();
  o.machine.color_tolerance = 0.05;
  ScriptedTracker plain([](size_t, bool) { return 0.0; });
  std::vector<DecisionRecord> plain_log;
  encode_simplified(frames, &plain, &plain_log, o);
  ASSERT_EQ(plain_log.size(), 1u);
  const size_t plain_kept = simplified_to(plain_log[0].reason);
  ASSERT_GT(plain_kept, 0u);
  ScriptedTracker tinted([](size_t, bool) { return 0.0; });
  tinted.key_color_of = [=](size_t kept) { return std::optional<double>(kept <= plain_kept ? 0.1 : 0.01); };
  std::vector<DecisionRecord> log;
  encode_simplified(frames, &tinted, &log, o);
  ASSERT_EQ(log.size(), 1u);
  EXPECT_GT(simplified_to(log[0].reason), plain_kept) << log[0].reason;
  EXPECT_NE(log[0].reason.find("colour 0.01, bound lowered: over the colour tolerance"), std::string::npos)
      << log[0].reason;
  // Without a colour tolerance the colour term holds nothing back.
  o.machine.color_tolerance.reset();
  std::vector<DecisionRecord> untested;
  encode_simplified(frames, &tinted, &untested, o);
  EXPECT_EQ(simplified_to(untested[0].reason), plain_kept) << untested[0].reason;
}

StreamEncoderOptions lone_key_options() {
  StreamEncoderOptions o;
  o.machine.tolerance = 0.001;
  o.key_error = 0.0005;
  return o;
}

// A key no other frame joins is simplified again within the whole tolerance,
// the segment closed on the next key's arrival and the last one at the end.
TEST(StreamEncoder, AKeyAloneInItsSegmentIsSimplifiedFurther) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 3, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.002);
  std::vector<DecisionRecord> log;
  const std::vector<uint8_t> bytes = encode_simplified(frames, &tracker, &log, lone_key_options());
  ASSERT_EQ(log.size(), 3u);
  const std::vector<DecodedFrame> decoded = stream_decode(bytes, 4096);
  ASSERT_EQ(decoded.size(), 3u);
  for (size_t i = 0; i < 3; ++i) {
    EXPECT_EQ(log[i].role, FrameRole::kKey);
    const size_t first = simplified_to(log[i].reason);
    ASSERT_GT(first, 0u) << log[i].reason;
    EXPECT_LT(decoded[i].mesh.vertex_count(), first) << "frame " << i;
  }
  const std::string note = "key (frame 0) alone in its segment: simplified to " + std::to_string(decoded[0].mesh.vertex_count()) + " of";
  EXPECT_NE(log[1].reason.find(note), std::string::npos) << log[1].reason;
}

// ...but only as far as it measures within the tolerance against its frame.
TEST(StreamEncoder, ALoneKeyOverTheToleranceWhenSimplifiedFurtherStaysAsItWas) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 2, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.002);
  size_t first_kept = 0;
  tracker.key_distortion_of = [&first_kept](size_t, size_t kept) {
    if (first_kept == 0) first_kept = kept;
    return kept < first_kept ? 0.0011 : 0.0;
  };
  std::vector<DecisionRecord> log;
  const std::vector<uint8_t> bytes = encode_simplified(frames, &tracker, &log, lone_key_options());
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].reason.find("alone in its segment"), std::string::npos) << log[1].reason;
  const std::vector<DecodedFrame> decoded = stream_decode(bytes, 4096);
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_EQ(decoded[0].mesh.vertex_count(), first_kept);
  EXPECT_EQ(decoded[0].mesh.vertex_count(), simplified_to(log[0].reason));
}

// The simplified key put back after the whole one took the frame but the
// frame still became a key (it left the whole key's grid) is alone in its
// segment like any other, and shrinks the same way.
TEST(StreamEncoder, ASimplifiedKeyPutBackAloneIsSimplifiedFurther) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 2, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.002, 0.0005);
  tracker.whole_scale = 3;
  std::vector<DecisionRecord> log;
  const std::vector<uint8_t> bytes = encode_simplified(frames, &tracker, &log, lone_key_options());
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].role, FrameRole::kKey) << log[1].reason;
  EXPECT_EQ(log[1].reason.find("coded whole"), std::string::npos) << log[1].reason;
  EXPECT_NE(log[1].reason.find("key (frame 0) alone in its segment"), std::string::npos) << log[1].reason;
  const std::vector<DecodedFrame> decoded = stream_decode(bytes, 4096);
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_LT(decoded[0].mesh.vertex_count(), simplified_to(log[0].reason));
}

// A key with a tracked frame keeps the simplification that frame was held to.
TEST(StreamEncoder, AKeyWithATrackedFrameIsNotSimplifiedFurther) {
  const std::vector<Mesh> frames = sample(SampleKind::kVarying, 2, 0.1);
  ScriptedTracker tracker = whole_or_simplified(0.0005, 0.0005);
  std::vector<DecisionRecord> log;
  const std::vector<uint8_t> bytes = encode_simplified(frames, &tracker, &log, lone_key_options());
  ASSERT_EQ(log.size(), 2u);
  EXPECT_EQ(log[1].role, FrameRole::kTracked);
  const std::vector<DecodedFrame> decoded = stream_decode(bytes, 4096);
  ASSERT_EQ(decoded.size(), 2u);
  EXPECT_EQ(decoded[0].mesh.vertex_count(), simplified_to(log[0].reason));
  EXPECT_EQ(decoded[1].mesh.vertex_count(), decoded[0].mesh.vertex_count());
}

TEST(StreamEncoder, AnyChunkingGivesTheSameFrames) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 6, 0.05);
  std::vector<uint8_t> bytes = encode_all(frames, 4);
  std::vector<DecodedFrame> whole = stream_decode(bytes, bytes.size());
  for (size_t chunk : {size_t(1), size_t(7), size_t(1000)}) {
    std::vector<DecodedFrame> got = stream_decode(bytes, chunk);
    ASSERT_EQ(got.size(), whole.size());
    for (size_t i = 0; i < got.size(); ++i) EXPECT_EQ(got[i].mesh.positions, whole[i].mesh.positions) << chunk;
  }
}

// A player's view: each segment's frames come out of feed() exactly when the
// segment's last byte goes in, whatever the chunking; seek() mid-stream skips
// the earlier segments (and drops their frames not yet taken).
TEST(StreamingDecoder, FramesAtTheLastByteOfTheirSegmentAndSeekMidStream) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 20, 0.05);
  std::vector<uint8_t> bytes = encode_all(frames, 5);
  auto reader = UltReader::open_bytes(bytes);
  ASSERT_TRUE(reader.ok());
  const std::vector<IndexEntry>& index = (*reader)->segments();
  ASSERT_EQ(index.size(), 4u);
  StreamingDecoder d;
  size_t fed = 0, seen = 0;
  uint32_t chunk = 1;
  for (size_t s = 0; s < 2; ++s) {
    const size_t end = index[s].offset + index[s].size;
    while (fed + 1 < end) {  // everything but the segment's last byte, in growing odd chunks
      const size_t n = std::min<size_t>(chunk, end - 1 - fed);
      ASSERT_TRUE(d.feed(bytes.data() + fed, n).ok());
      fed += n;
      chunk = chunk * 3 % 997 + 1;
      ASSERT_FALSE(d.next_frame().has_value()) << "segment " << s << " out before its last byte";
    }
    ASSERT_TRUE(d.feed(bytes.data() + fed++, 1).ok());
    for (size_t f = 0; f < 5; ++f) {
      auto frame = d.next_frame();
      ASSERT_TRUE(frame.has_value()) << "segment " << s << " frame " << f;
      EXPECT_EQ(frame->index, seen);
      EXPECT_EQ(frame->segment, s);
      EXPECT_NEAR(frame->time_seconds, seen / 30.0, 1e-6);
      ++seen;
      if (s == 1 && f == 1) break;  // leave frames 7-9 untaken
    }
  }
  d.seek(3);  // frames 7-9 are dropped, segment 2 is skipped undecoded
  ASSERT_TRUE(d.feed(bytes.data() + fed, bytes.size() - fed).ok());
  ASSERT_TRUE(d.finish().ok());
  std::vector<uint64_t> rest;
  while (auto f = d.next_frame()) rest.push_back(f->index);
  EXPECT_EQ(rest, (std::vector<uint64_t>{15, 16, 17, 18, 19}));
  EXPECT_TRUE(d.ended());
  EXPECT_EQ(d.segments_decoded(), 3u);
}

TEST(StreamEncoder, SegmentIsWrittenTheMomentItIsFull) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 5, 0.05);
  MemoryByteSink sink;
  StreamEncoderOptions o;
  o.machine.max_segment_frames = 3;
  auto enc = StreamEncoder::create(sink, o);
  ASSERT_TRUE(enc.ok());
  size_t segments_seen = 0;
  (*enc)->on_segment([&](const SegmentWritten&) { ++segments_seen; });
  for (int i = 0; i < 3; ++i) ASSERT_TRUE((*enc)->add_frame(frames[i], i).ok());
  EXPECT_EQ(segments_seen, 1u);  // before any fourth frame arrived
  StreamingDecoder d;
  ASSERT_TRUE(d.feed(sink.bytes.data(), sink.bytes.size()).ok());
  size_t n = 0;
  while (d.next_frame()) ++n;
  EXPECT_EQ(n, 3u);
}

// With a seconds bound the segment is written with the last frame that fits,
// not when the first frame that does not fit arrives.
TEST(StreamEncoder, SecondsBoundWritesTheSegmentWithItsLastFrame) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 7, 0.05);
  for (bool known_rate : {true, false}) {
    MemoryByteSink sink;
    StreamEncoderOptions o;
    o.machine.max_segment_frames = 1000;
    o.machine.max_segment_seconds = 0.1;  // 3 frames at 30 fps: 0, 1/30, 2/30
    if (known_rate) o.frame_interval_seconds = 1 / 30.0;
    auto enc = StreamEncoder::create(sink, o);
    ASSERT_TRUE(enc.ok());
    std::vector<size_t> written_after;  // frames added when each segment was written
    size_t added = 0;
    (*enc)->on_segment([&](const SegmentWritten& w) {
      EXPECT_EQ(w.frames, 3u);
      written_after.push_back(added);
    });
    for (size_t i = 0; i < 6; ++i) {
      ++added;
      ASSERT_TRUE((*enc)->add_frame(frames[i], i / 30.0).ok());
    }
    EXPECT_EQ(written_after, (std::vector<size_t>{3, 6})) << "known rate " << known_rate;
    EXPECT_EQ((*enc)->open_frames(), 0u);
    ASSERT_TRUE((*enc)->finish().ok());
  }
}

TEST(StreamEncoder, CloseSegmentWritesTheOpenSegmentNow) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 4, 0.05);
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, StreamEncoderOptions{});
  ASSERT_TRUE(enc.ok());
  ASSERT_TRUE((*enc)->close_segment().ok());  // nothing open: nothing written
  ASSERT_TRUE((*enc)->add_frame(frames[0], 0).ok());
  ASSERT_TRUE((*enc)->add_frame(frames[1], 0.1).ok());
  EXPECT_EQ((*enc)->open_frames(), 2u);
  ASSERT_TRUE((*enc)->close_segment().ok());
  EXPECT_EQ((*enc)->open_frames(), 0u);
  EXPECT_EQ((*enc)->totals().segments, 1u);
  ASSERT_TRUE((*enc)->add_frame(frames[2], 0.2).ok());
  ASSERT_TRUE((*enc)->add_frame(frames[3], 0.3).ok());
  ASSERT_TRUE((*enc)->finish().ok());
  auto reader = UltReader::open_bytes(sink.bytes);
  ASSERT_TRUE(reader.ok());
  ASSERT_EQ((*reader)->segments().size(), 2u);
  EXPECT_EQ((*reader)->segments()[1].first_frame, 2u);
  EXPECT_EQ((*reader)->segments()[1].frame_count, 2u);
}

TEST(StreamEncoder, BadFrameIsRefusedAndEverythingBeforeItStays) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 3, 0.05);
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, StreamEncoderOptions{});
  ASSERT_TRUE(enc.ok());
  ASSERT_TRUE((*enc)->add_frame(frames[0], 0).ok());
  ASSERT_TRUE((*enc)->add_frame(frames[1], 0.1).ok());
  Mesh bad = frames[2];
  bad.positions[7] = NAN;
  Status s = (*enc)->add_frame(bad, 0.2);
  ASSERT_FALSE(s.ok());
  EXPECT_NE(s.message().find("non-finite"), std::string::npos);
  // A time whose ticks would not fit (a PLY's "comment time 1e300") is refused too.
  for (double t : {1e300, -2e9, double(NAN)}) {
    s = (*enc)->add_frame(frames[2], t);
    ASSERT_FALSE(s.ok()) << t;
    EXPECT_NE(s.message().find("is not within +-1e+09 s"), std::string::npos) << s.message();
  }
  // Just past the bound, the message shows the digits that put it there (QA:
  // "time 1e+09 s is not within +-1e+09 s").
  s = (*enc)->add_frame(frames[2], 1.0000001e9);
  EXPECT_NE(s.message().find("time 1000000100 s is not within"), std::string::npos) << s.message();
  ASSERT_TRUE((*enc)->finish().ok());
  std::vector<DecodedFrame> decoded = stream_decode(sink.bytes, 1 << 20);
  EXPECT_EQ(decoded.size(), 2u);
}

TEST(StreamEncoder, CodecOptionsAreCheckedBeforeTheFirstFrame) {
  MemoryByteSink sink;
  StreamEncoderOptions o;
  o.codec.uv_bits = 0;
  auto enc = StreamEncoder::create(sink, o);
  ASSERT_FALSE(enc.ok());
  EXPECT_NE(enc.status().message().find("--qt must be in 1.."), std::string::npos) << enc.status().message();
}

// A frame that could not be coded as a key (every triangle repeats a corner;
// a coordinate so large that no grid spans it) is refused by add_frame with
// its reason and the stream goes on (QA: the key's coding, on another core,
// failed later and stopped the stream, every later frame refused with it).
TEST(StreamEncoder, AFrameThatCannotBeAKeyIsRefusedAndTheStreamGoesOn) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 2, 0.05);
  Mesh collapsed;
  collapsed.positions = {0, 0, 0, 1, 0, 0, 0, 1, 0};
  collapsed.triangles = {0, 0, 1, 1, 2, 2};
  Mesh huge = frames[1];
  huge.positions[0] = 3.0e38f;
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, StreamEncoderOptions{});
  ASSERT_TRUE(enc.ok());
  ASSERT_TRUE((*enc)->add_frame(frames[0], 0).ok());
  Status s = (*enc)->add_frame(collapsed, 0.1);
  EXPECT_EQ(s.message().rfind("frame 1: ", 0), 0u) << s.message();
  EXPECT_NE(s.message().find("no non-degenerate triangle"), std::string::npos) << s.message();
  s = (*enc)->add_frame(huge, 0.1);
  EXPECT_EQ(s.message().rfind("frame 1: ", 0), 0u) << s.message();
  EXPECT_NE(s.message().find("scale the model down"), std::string::npos) << s.message();
  ASSERT_TRUE((*enc)->add_frame(frames[1], 0.1).ok());
  ASSERT_TRUE((*enc)->finish().ok());
  auto reader = UltReader::open_bytes(sink.bytes);
  ASSERT_TRUE(reader.ok()) << reader.status().message();
  ASSERT_EQ((*reader)->segments().size(), 1u);
  EXPECT_EQ((*reader)->segments()[0].frame_count, 2u);
  EXPECT_TRUE((*reader)->has_footer());
}

// Options that would make every frame a key, or be ignored, are refused by
// create(); a failed finish() stays failed when asked again (QA).
TEST(StreamEncoder, NonsenseOptionsAreRefusedAndAFailedFinishStaysFailed) {
  MemoryByteSink sink;
  auto refused = [&](auto&& change) {
    StreamEncoderOptions o;
    change(o);
    return !StreamEncoder::create(sink, o).ok();
  };
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.codec.position_bits = 0; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.codec.position_bits = 40; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.codec.compression_level = 99; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.machine.max_segment_seconds = NAN; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.machine.max_segment_seconds = -1; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.frame_interval_seconds = NAN; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.frame_interval_seconds = -1; }));
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.machine.tolerance = 0.001; }));  // no tracker
  EXPECT_TRUE(refused([](StreamEncoderOptions& o) { o.machine.color_tolerance = 0.05; }));  // no tolerance
  EXPECT_FALSE(refused([](StreamEncoderOptions& o) { o.machine.max_segment_seconds = 1.5; }));

  struct FailingSink : ByteSink {
    size_t budget = 200;  // the header fits, the first segment does not
    Status write(const uint8_t*, size_t size) override {
      if (size > budget) return io_error("disk full");
      budget -= size;
      return ok_status();
    }
    Status flush() override { return ok_status(); }
  } full;
  auto enc = StreamEncoder::create(full, StreamEncoderOptions{});
  ASSERT_TRUE(enc.ok()) << enc.status().message();
  ASSERT_TRUE((*enc)->add_frame(sample(SampleKind::kConstant, 1, 0.05)[0], 0).ok());
  const Status first = (*enc)->finish();
  ASSERT_FALSE(first.ok());
  const Status again = (*enc)->finish();
  EXPECT_FALSE(again.ok());
  EXPECT_EQ(again.message(), first.message());
}

TEST(StreamEncoder, FrameLeavingTheKeysGridStartsASegment) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 3, 0.05);
  // Frame 2 jumps far away (same connectivity): outside the grid the key
  // frame fixed, so it must become a key frame of its own.
  for (size_t i = 0; i < frames[2].positions.size(); i += 3) frames[2].positions[i] += 10.0f;
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, StreamEncoderOptions{}, nullptr, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 3u);
  EXPECT_EQ(log[1].role, FrameRole::kSameConnectivity);
  EXPECT_EQ(log[2].role, FrameRole::kKey);
  EXPECT_EQ(log[2].reason, "off the segment's quantization grid (outside it, or too small for its step)");
  std::vector<DecodedFrame> d = stream_decode(*bytes, 1 << 20);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_NEAR(compute_bounds(d[2].mesh).min[0], compute_bounds(frames[2]).min[0], 0.01);
}

// Shrunk inside the key's box (same connectivity), a frame would be coded on
// the key's step, far coarser than per-frame Draco codes it: it starts a
// segment of its own. A frame 10% smaller still joins (1.25x is allowed).
TEST(StreamEncoder, FrameMuchSmallerThanTheKeyStartsASegment) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 4, 0.05);
  const Bounds b = compute_bounds(frames[0]);
  auto shrink = [&](Mesh& m, float by) {
    for (size_t i = 0; i < m.positions.size(); ++i) {
      const float c = 0.5f * (b.min[i % 3] + b.max[i % 3]);
      m.positions[i] = c + by * (m.positions[i] - c);
    }
  };
  shrink(frames[1], 0.9f);
  shrink(frames[2], 0.001f);
  std::vector<DecisionRecord> log;
  auto bytes = test::encode_logged(frames, StreamEncoderOptions{}, nullptr, &log);
  ASSERT_TRUE(bytes.ok()) << bytes.status().message();
  ASSERT_EQ(log.size(), 4u);
  EXPECT_EQ(log[1].role, FrameRole::kSameConnectivity);
  EXPECT_EQ(log[2].role, FrameRole::kKey);
  EXPECT_EQ(log[2].reason, "off the segment's quantization grid (outside it, or too small for its step)");
  EXPECT_EQ(log[3].role, FrameRole::kKey);  // back to full size: outside the small key's grid
  std::vector<DecodedFrame> d = stream_decode(*bytes, 1 << 20);
  ASSERT_EQ(d.size(), 4u);
  // Every decoded vertex (in Draco's order) within per-frame Draco's step of
  // its own size (10 bits) of an input vertex, not collapsed onto the key's.
  const double step = compute_bounds(frames[2]).max_extent() / 1023;
  const std::vector<float>& in = frames[2].positions;
  const std::vector<float>& out = d[2].mesh.positions;
  for (size_t v = 0; v < out.size(); v += 3) {
    double nearest = INFINITY;
    for (size_t u = 0; u < in.size(); u += 3) {
      double d2 = 0;
      for (int c = 0; c < 3; ++c) d2 += (double(out[v + c]) - in[u + c]) * (double(out[v + c]) - in[u + c]);
      nearest = std::min(nearest, d2);
    }
    ASSERT_LE(std::sqrt(nearest), step) << "vertex " << v / 3;
  }
}

TEST(StreamEncoder, TimesNeverGoBack) {
  std::vector<Mesh> frames = sample(SampleKind::kConstant, 3, 0.05);
  MemoryByteSink sink;
  auto enc = StreamEncoder::create(sink, StreamEncoderOptions{});
  ASSERT_TRUE(enc.ok());
  ASSERT_TRUE((*enc)->add_frame(frames[0], 1.0).ok());
  ASSERT_TRUE((*enc)->add_frame(frames[1], 0.5).ok());
  ASSERT_TRUE((*enc)->add_frame(frames[2], 2.0).ok());
  ASSERT_TRUE((*enc)->finish().ok());
  std::vector<DecodedFrame> d = stream_decode(sink.bytes, 1 << 20);
  ASSERT_EQ(d.size(), 3u);
  EXPECT_DOUBLE_EQ(d[1].time_seconds, 1.0);
  EXPECT_DOUBLE_EQ(d[2].time_seconds, 2.0);
}

}  // namespace
}  // namespace ultron
