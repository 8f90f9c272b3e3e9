#include "ultron/stream_encoder.h"

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <future>

#include "key_simplification.h"

namespace ultron {
namespace {

double milliseconds_since(std::chrono::steady_clock::time_point t0) {
  return std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
}

uint64_t ply_size_estimate(const Mesh& m) {
  const uint64_t per_vertex = 12 + (m.has_normals() ? 12 : 0) + (m.has_uvs() ? 8 : 0) + m.color_channels;
  return 200 + m.vertex_count() * per_vertex + m.triangle_count() * 13;
}

}  // namespace

// Bounds tried for a simplified key (each half the one before) before it is
// kept whole.
constexpr int kSimplifyAttempts = 3;
// The log's reason for a simplified key its tracker could not measure.
constexpr const char kNotMeasurable[] = "not measurable";
// Over this a frame is not tracked (triangle_box_overlap): 2.5 at most on
// ../shared/data, 7-8 for a flat grid, 76 and more where a search's cost
// grows with the frame's size.
constexpr double kMaxTriangleBoxOverlap = 32;
// A key alone in its segment is simplified again, from twice the tolerance
// down by a factor of sqrt(2) while it measures over the tolerance (none at or
// below the bound it has). From 2.83 times the tolerance tvm-collision at
// 0.0003 was 3% smaller again but 0.35 dB lower, below what lowering the
// tolerance buys for those bytes.
constexpr double kLoneKeyFirstBound = 2.0;
constexpr int kLoneKeyAttempts = 4;

struct StreamEncoder::Impl {
  StreamEncoderOptions options;
  FrameTracker* tracker = nullptr;
  std::unique_ptr<UltWriter> writer;
  KeyframeMachine machine{MachineOptions{}};
  // The open segment: its key (what later frames are compared with) and the
  // encoder that has already coded every frame it took.
  std::unique_ptr<SegmentEncoder> segment;
  // A new key's Draco coding, the longest step of starting a segment (about
  // 60 ms for 20k vertices), runs on the other core while the tracker starts
  // its own segment and tracks the next frame; it is waited for when a frame
  // is coded into the segment or the segment closes. Its errors surface then,
  // named by the key's frame.
  std::future<Result<std::unique_ptr<SegmentEncoder>>> starting;
  uint64_t starting_frame = 0;
  Mesh key;  // as coded and tracked
  // With key_error: which vertices of its frame the key kept, so that later
  // frames of that connectivity are measured on them.
  std::optional<KeyReduction> reduction;
  // A simplified key's frame, whole, while the key is alone in its segment:
  // if the next frame is over the tolerance on the simplified key, the
  // segment starts again on this (restart_on_whole_key); if the segment
  // closes with the key alone, the key is simplified further from this
  // (smaller_lone_key).
  std::optional<Mesh> whole_key;
  double key_bound = 0;  // the bound the open segment's key was simplified within
  // The simplified key's segment while that frame is tried on the whole key:
  // back in place if the frame still ends up a key of its own (it may leave
  // the whole key's grid), so that the segment written is the smaller one.
  struct SetAside {
    std::unique_ptr<SegmentEncoder> segment;
    Mesh key;
    std::optional<KeyReduction> reduction;
  };
  std::optional<SetAside> set_aside;
  std::vector<int64_t> open_ticks;
  uint64_t open_first_frame = 0;
  int64_t last_ticks = INT64_MIN;
  std::optional<double> last_time;       // seconds, of the previous frame
  std::optional<double> last_interval;   // seconds between the last two frames
  double ticks_per_second = 1e6;
  EncoderTotals totals;
  bool finished = false;
  Status finish_status;  // what finish() returned
  Status stopped;  // a key frame that could not be coded: no frame joins after it
  // False for a key without a triangle once merged (all corners at one point):
  // nothing is tracked onto it, frames of other connectivity start segments.
  bool key_has_surface = true;
  std::function<void(const DecisionRecord&)> on_decision;
  std::function<void(const SegmentWritten&)> on_segment;

  // With a seconds bound: would a frame one interval after `time_seconds`
  // fall outside the open segment? The interval is a guess (--fps, else the
  // last one seen), slightly enlarged so that rounding in `i / fps` times
  // never leaves a segment waiting for a frame that cannot join it.
  bool next_frame_cannot_join(double time_seconds) const {
    if (!options.machine.max_segment_seconds || !machine.open()) return false;
    const std::optional<double> interval = options.frame_interval_seconds ? options.frame_interval_seconds : last_interval;
    if (!interval || !(*interval > 0)) return false;
    return !machine.has_room(time_seconds + *interval * (1 + 1e-6));
  }

  bool segment_open() const { return segment || starting.valid(); }

  // The key of a new segment simplified within key_error, the bound halved
  // while the key measures over the tolerance against its own frame (so
  // that the key, like every other frame of its segment, stays within it),
  // then whole; the tracker is started on it. Returns the log's note.
  Result<std::string> start_simplified_key(const Mesh& frame) {
    double bound = options.key_error;
    std::string missed;  // why the last bound's key was refused, for the log
    for (int attempt = 0;; ++attempt) {
      if (attempt == kSimplifyAttempts) bound = 0;
      SimplifiedKey simplified = simplify_key(frame, bound);
      tracker->start_segment(simplified.mesh, frame.vertex_count());
      // The whole key is the frame: nothing to measure, nothing to refuse it.
      // A simplified one that cannot be measured (its tree refuses what the
      // simplification left) is taken as over the tolerance.
      Distortion distortion;
      if (bound > 0) {
        const Result<Distortion> measured = tracker->key_distortion(frame, simplified.source_vertices);
        if (!measured.ok() || !within_tolerance(options.machine, *measured)) {
          missed = !measured.ok()                                     ? kNotMeasurable
                   : measured->geometry > *options.machine.tolerance ? "over the tolerance"
                                                                     : "over the colour tolerance";
          bound /= 2;
          continue;
        }
        distortion = *measured;
      }
      char note[224];
      if (bound == 0 && attempt > 0) {
        std::snprintf(note, sizeof note, "; kept whole: simplified within %s",
                      missed == kNotMeasurable ? "the last bound it could not be measured"
                                               : ("each bound it measured " + missed).c_str());
      } else {
        char color[48] = "";
        if (distortion.color) std::snprintf(color, sizeof color, ", colour %.3g", *distortion.color);
        const std::string lowered = attempt ? ", bound lowered: " + missed : "";
        std::snprintf(note, sizeof note, "; simplified to %zu of %zu vertices (error %.3g, measured %.3g%s%s)",
                      simplified.mesh.vertex_count(), frame.vertex_count(), simplified.error, distortion.geometry,
                      color, lowered.c_str());
      }
      reduction = KeyReduction{frame.vertex_count(), frame.triangles, std::move(simplified.source_vertices)};
      key = std::move(simplified.mesh);
      whole_key.reset();
      if (bound > 0) whole_key = frame;
      key_bound = bound;
      return std::string(note);
    }
  }

  // Codes `key` as the new segment's key on the other core.
  void start_coding() {
    starting = std::async(std::launch::async, [key = key, codec = options.codec] { return SegmentEncoder::start(key, codec); });
  }

  // The open segment starts again on its key's whole frame (the tracker must
  // be on it already); the simplified one is set aside.
  Status restart_on_whole_key() {
    ULTRON_RETURN_IF_ERROR(wait_for_segment());
    set_aside = SetAside{std::move(segment), std::move(key), std::move(reduction)};
    segment.reset();
    reduction.reset();
    key = std::move(*whole_key);
    whole_key.reset();
    start_coding();
    return ok_status();
  }

  // The frame after a simplified key, over the tolerance on it, tried on the
  // key's whole frame. When that takes it the segment starts again on the
  // whole key, and what the whole key made of the frame is returned (empty
  // for a frame of the key's own connectivity, `measured`: it joins as
  // such); otherwise nothing, and the frame becomes a key of its own.
  Result<std::optional<FrameTracker::Tracked>> try_whole_key(const Mesh& frame, bool measured) {
    tracker->start_segment(*whole_key, whole_key->vertex_count());
    std::optional<FrameTracker::Tracked> taken;
    if (measured) {
      if (same_attribute_layout(*whole_key, frame)) taken = FrameTracker::Tracked{};
    } else {
      // A try: when it fails the frame is a key, as without it.
      Result<FrameTracker::Tracked> again = tracker->track(frame);
      if (again.ok() && within_tolerance(options.machine, Distortion{again->distortion, again->color_distortion}))
        taken = std::move(*again);
    }
    if (!taken) return taken;
    ULTRON_RETURN_IF_ERROR(restart_on_whole_key());
    // Should the whole key not code where its simplification did, the
    // simplified segment stays as it was and the frame is a key, as without
    // the try.
    Result<std::unique_ptr<SegmentEncoder>> whole = starting.get();
    if (!whole.ok()) {
      restore_simplified_key();
      return std::optional<FrameTracker::Tracked>();
    }
    segment = std::move(*whole);
    return taken;
  }

  // The set-aside simplified segment back in place; the whole key's coding
  // is dropped, errors and all (nothing of it is written).
  void restore_simplified_key() {
    if (starting.valid()) (void)starting.get();
    segment = std::move(set_aside->segment);
    whole_key = std::move(key);
    key = std::move(set_aside->key);
    reduction = std::move(set_aside->reduction);
    set_aside.reset();
  }

  Status wait_for_segment() {
    if (!starting.valid()) return ok_status();
    Result<std::unique_ptr<SegmentEncoder>> started = starting.get();
    if (!started.ok()) {
      // The open segment has no coder: later frames have nothing to join
      // and the frame numbers would skip its key, so the stream stops here.
      stopped = started.status().with_context("frame " + std::to_string(starting_frame));
      // Its frame is not in the stream: the totals say what was written.
      --totals.frames;
      --totals.key_frames;
      return stopped;
    }
    segment = std::move(*started);
    return ok_status();
  }

  // A segment that closes with its simplified key alone held no other frame
  // to the tolerance on that key, so the key may use all of it, not just
  // key_error: simplified again within larger bounds while it measures
  // within the tolerance against its frame, and kept when it codes smaller.
  // On tvm-collision at --tolerance 0.0003 (14 such keys) 130138 -> 107279
  // bytes, 74.89 -> 74.45 dB. Returns the log's note, empty if nothing changed;
  // a step that fails leaves the segment as it was coded, which is valid.
  std::string smaller_lone_key(EncodedSegment* encoded) {
    const double tolerance = *options.machine.tolerance;
    double bound = std::min(kLoneKeyFirstBound * tolerance, kMaxKeyError);
    for (int attempt = 0; attempt < kLoneKeyAttempts && bound > key_bound; ++attempt, bound /= std::sqrt(2.0)) {
      SimplifiedKey simplified = simplify_key(*whole_key, bound);
      if (simplified.mesh.vertex_count() >= key.vertex_count()) return std::string();
      tracker->start_segment(simplified.mesh, whole_key->vertex_count());
      const Result<Distortion> distortion = tracker->key_distortion(*whole_key, simplified.source_vertices);
      if (!distortion.ok()) return std::string();
      if (!within_tolerance(options.machine, *distortion)) continue;
      Result<std::unique_ptr<SegmentEncoder>> alone = SegmentEncoder::start(simplified.mesh, options.codec);
      if (!alone.ok()) return std::string();
      Result<EncodedSegment> smaller = (*alone)->finish();
      if (!smaller.ok() || smaller->payload.size() >= encoded->payload.size()) return std::string();
      char color[48] = "";
      if (distortion->color) std::snprintf(color, sizeof color, ", colour %.3g", *distortion->color);
      char note[240];
      std::snprintf(note, sizeof note,
                    "; key (frame %llu) alone in its segment: simplified to %zu of %zu vertices (error %.3g, measured %.3g%s)",
                    (unsigned long long)starting_frame, simplified.mesh.vertex_count(), whole_key->vertex_count(),
                    simplified.error, distortion->geometry, color);
      *encoded = std::move(*smaller);
      return std::string(note);
    }
    return std::string();
  }

  // `note`, when given, gets what smaller_lone_key did.
  Status close_segment(std::string* note = nullptr) {
    ULTRON_RETURN_IF_ERROR(wait_for_segment());
    if (!segment) {
      whole_key.reset();
      return ok_status();
    }
    const auto t0 = std::chrono::steady_clock::now();
    const uint32_t frames = segment->frames();
    auto encoded = segment->finish();
    segment.reset();
    if (!encoded.ok()) return encoded.status().with_context("segment " + std::to_string(totals.segments));
    if (whole_key && frames == 1) {
      const std::string shrunk = smaller_lone_key(&*encoded);
      if (note) *note += shrunk;
    }
    whole_key.reset();
    SegmentPacket packet;
    packet.info.number = totals.segments;
    packet.info.first_frame = open_first_frame;
    packet.info.timestamps = open_ticks;
    packet.payload = std::move(encoded->payload);
    const uint64_t before = writer->bytes_written();
    ULTRON_RETURN_IF_ERROR(writer->write_segment(packet));
    SegmentWritten report;
    report.number = totals.segments;
    report.first_frame = open_first_frame;
    report.frames = frames;
    report.bytes = writer->bytes_written() - before;
    report.stats = encoded->stats;
    report.encode_milliseconds = milliseconds_since(t0);
    ++totals.segments;
    totals.bytes_written = writer->bytes_written();
    open_first_frame += frames;
    open_ticks.clear();
    if (on_segment) on_segment(report);
    return ok_status();
  }
};

StreamEncoder::StreamEncoder() : impl_(std::make_unique<Impl>()) {}
StreamEncoder::~StreamEncoder() = default;

Result<std::unique_ptr<StreamEncoder>> StreamEncoder::create(ByteSink& sink, const StreamEncoderOptions& options,
                                                             FrameTracker* tracker) {
  if (options.machine.max_segment_frames < 1) return invalid_argument("--max-segment must be at least 1 frame");
  // Each of these as NaN or negative passed, and then made every frame a key
  // or was ignored (QA).
  const MachineOptions& m = options.machine;
  if (m.max_segment_seconds && !(*m.max_segment_seconds > 0 && *m.max_segment_seconds <= kMaxFrameSeconds))
    return invalid_argument("--max-segment in seconds must be more than 0 and at most 1e9");
  if (options.frame_interval_seconds &&
      !(*options.frame_interval_seconds > 0 && *options.frame_interval_seconds <= kMaxFrameSeconds))
    return invalid_argument("the frame interval (--fps) must be more than 0 s and at most 1e9 s");
  if (m.tolerance && !(*m.tolerance > 0 && *m.tolerance < 1))
    return invalid_argument("--tolerance is a distance relative to the bounding-box diagonal, more than 0 and less than 1");
  if (m.color_tolerance && !(*m.color_tolerance > 0 && *m.color_tolerance < 1))
    return invalid_argument("--color-tolerance is a colour RMS relative to 255, more than 0 and less than 1");
  if (m.color_tolerance && !m.tolerance)
    return invalid_argument("--color-tolerance needs --tolerance: it is about tracked frames");
  ULTRON_RETURN_IF_ERROR(check_codec_options(options.codec));
  if (!(options.key_error >= 0 && options.key_error <= kMaxKeyError)) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", kMaxKeyError);
    return invalid_argument(std::string("--key-error is a distance relative to the bounding-box diagonal, from 0 to ") + limit);
  }
  if (options.key_error > 0 && !(tracker && options.machine.tolerance))
    return invalid_argument("--key-error needs --tolerance: frames are held to it against the simplified key");
  if (m.tolerance && !tracker) return invalid_argument("--tolerance needs a tracker: there is nothing to track frames with");
  std::unique_ptr<StreamEncoder> e(new StreamEncoder());
  Impl& s = *e->impl_;
  s.options = options;
  s.tracker = tracker;
  s.machine = KeyframeMachine(options.machine);
  StreamHeader header;
  header.codec_id = kSegmentCodecId;
  header.codec_version = kSegmentCodecVersion;
  header.codec_config = encode_codec_config(options.codec);
  s.ticks_per_second = double(header.timebase_den) / double(header.timebase_num);
  ULTRON_ASSIGN_OR_RETURN(s.writer, UltWriter::create(sink, header));
  if (!options.metadata_json.empty()) ULTRON_RETURN_IF_ERROR(s.writer->write_metadata(options.metadata_json));
  s.totals.bytes_written = s.writer->bytes_written();
  return e;
}

Status StreamEncoder::add_frame(const Mesh& mesh, double time_seconds) {
  Impl& s = *impl_;
  if (s.finished) return invalid_argument("stream already finished");
  if (!s.stopped.ok()) return s.stopped;
  ULTRON_RETURN_IF_ERROR(validate_mesh(mesh).with_context("frame " + std::to_string(s.totals.frames)));
  if (!(std::fabs(time_seconds) <= kMaxFrameSeconds)) {
    // The shortest digits that read back as the time: %g rounded 1.0000001e9
    // to the bound itself (QA), %.17g writes 1e300 as 1.0000000000000001e+300.
    char time[32];
    const auto end = std::to_chars(time, time + sizeof time, time_seconds).ptr;
    char bound[32];
    std::snprintf(bound, sizeof bound, "%g", kMaxFrameSeconds);
    return invalid_argument("frame " + std::to_string(s.totals.frames) + ": time " + std::string(time, end) +
                            " s is not within +-" + bound + " s");
  }
  const auto t0 = std::chrono::steady_clock::now();
  // Tracking follows the surface, so a frame's coincident copies of a vertex
  // (a capture's texture seams) become one vertex: the key frame is that many
  // points smaller in Draco, and the tracker's walks and smoothness cross the
  // seams instead of letting the pieces drift apart. Without tracking every
  // vertex stays, coincident or not: a later frame may move the copies apart.
  bool tracking = s.tracker && s.options.machine.tolerance;
  Mesh welded;
  if (tracking) {
    welded = weld_coincident_vertices(mesh);
    // A frame that merging leaves without a triangle (all its corners at one
    // point), or whose triangles all lack area (corners on one line), has no
    // surface to track or be tracked to: it is coded as it is, as without
    // --tolerance (QA: the encode stopped at either). So is a frame whose
    // triangles' boxes overlap so much that every closest-point search would
    // test hundreds of them (triangle_box_overlap; QA's fans to a stray vertex).
    if (!validate_mesh(welded).ok() || !has_area(welded) || triangle_box_overlap(welded) > kMaxTriangleBoxOverlap)
      tracking = false;
  }
  const Mesh& frame = tracking ? welded : mesh;
  // A frame that could not be a key is refused now, the stream as it was: its
  // coding as a key runs on another core, and a failure there stops the
  // stream (QA: a coordinate of 3e38 left no grid, and every later frame was
  // refused with that error).
  ULTRON_RETURN_IF_ERROR(check_key_frame(frame, s.options.codec).with_context("frame " + std::to_string(s.totals.frames)));

  FrameFacts facts;
  facts.time_seconds = time_seconds;
  DecisionRecord record;
  record.frame = s.totals.frames;
  std::optional<FrameTracker::Tracked> tracked;
  std::string retry_note;  // a simplified key coded whole after all
  std::string tracking_note;  // why the tracker could not take the frame
  if (s.segment_open()) {
    // A frame of the connectivity a simplified key came from is the key's
    // vertices already, but not its surface: measured, not registered.
    std::optional<Mesh> known;
    if (s.reduction && s.reduction->matches(frame)) known = s.reduction->reduce(frame, s.key);
    facts.same_connectivity = !s.reduction && same_connectivity(s.key, frame);
    facts.compatible = same_attribute_layout(s.key, known ? *known : frame);
    if (facts.same_connectivity) {
      ULTRON_RETURN_IF_ERROR(s.wait_for_segment());
      facts.on_grid = s.segment->accepts(frame).ok();
    }
    if (!facts.same_connectivity && facts.compatible && tracking && s.key_has_surface &&
        s.machine.has_room(time_seconds)) {
      const bool measured = known.has_value();
      auto t = known ? s.tracker->measure(frame, std::move(*known)) : s.tracker->track(frame);
      // A frame the tracker cannot take (its trees refuse what a degenerate
      // frame or deformation leaves them) is a key, like one not tracked, and
      // the stream goes on: it had stopped there, live input and all.
      if (!t.ok()) tracking_note = "; not tracked: " + t.status().message();
      // A key simplified so far that the very next frame cannot be held to
      // the tolerance on it (near the tolerance, a simplified key's first
      // tracked frame starts closer to it) is not worth a segment of one
      // frame: the key is coded whole instead when that takes the frame. On
      // the varying sample at --tolerance 0.0002 every frame had become a key
      // (562922 bytes, 30 keys, against 485853 and 14 with whole keys).
      if (t.ok() && s.whole_key && s.machine.open_length() == 1 &&
          !within_tolerance(s.options.machine, Distortion{t->distortion, t->color_distortion})) {
        ULTRON_ASSIGN_OR_RETURN(std::optional<FrameTracker::Tracked> taken, s.try_whole_key(frame, measured));
        if (taken) {
          char note[160];
          std::snprintf(note, sizeof note, "; key (frame %llu) coded whole: on its simplified key %.6g",
                        (unsigned long long)s.starting_frame, t->distortion);
          if (t->color_distortion)
            std::snprintf(note + std::strlen(note), sizeof note - std::strlen(note), ", colour %.6g", *t->color_distortion);
          retry_note = note;
          facts.same_connectivity = measured;
          t = std::move(*taken);
        }
      }
      ULTRON_RETURN_IF_ERROR(s.wait_for_segment());
      if (!t.ok()) {
        // Nothing measured: the machine makes it a key.
      } else if (facts.same_connectivity) {
        facts.on_grid = s.segment->accepts(frame).ok();
      } else {
        facts.distortion = t->distortion;
        facts.color_distortion = t->color_distortion;
        facts.on_grid = s.segment->accepts(t->deformed).ok();
        record.distortion = t->distortion;
        record.color_distortion = t->color_distortion;
        record.registration_iterations = t->iterations;
        tracked = std::move(*t);
      }
    }
  }
  const Decision d = s.machine.on_frame(facts);
  if (s.set_aside) {
    if (d.role == FrameRole::kKey) {
      s.restore_simplified_key();
      retry_note.clear();
    } else {
      s.set_aside.reset();
    }
  }
  std::string lone_note;  // what the previous segment's lone key became
  if (d.closes_previous) ULTRON_RETURN_IF_ERROR(s.close_segment(&lone_note));

  int64_t ticks = std::llround(time_seconds * s.ticks_per_second);
  if (ticks < s.last_ticks) ticks = s.last_ticks;  // times never go back
  s.last_ticks = ticks;
  // Each frame is coded now: closing the segment later only flushes it.
  const std::string where = "frame " + std::to_string(s.totals.frames);
  std::string key_note;  // what simplification did to a new key
  switch (d.role) {
    case FrameRole::kKey: {
      s.key_has_surface = tracking || !(s.tracker && s.options.machine.tolerance);
      if (s.options.key_error > 0 && s.key_has_surface) {
        Result<std::string> note = s.start_simplified_key(frame);
        if (!note.ok()) return note.status().with_context(where);
        key_note = std::move(*note);
      } else {
        s.key = frame;
        s.reduction.reset();
      }
      s.starting_frame = s.totals.frames;
      s.start_coding();
      if (s.tracker && !s.reduction && s.key_has_surface) s.tracker->start_segment(s.key, frame.vertex_count());
      ++s.totals.key_frames;
      break;
    }
    case FrameRole::kSameConnectivity:
      s.whole_key.reset();  // the key is no longer alone
      ULTRON_RETURN_IF_ERROR(s.wait_for_segment());
      ULTRON_RETURN_IF_ERROR(s.segment->add(frame).with_context(where));
      break;
    case FrameRole::kTracked:
      s.whole_key.reset();
      ULTRON_RETURN_IF_ERROR(s.wait_for_segment());
      ULTRON_RETURN_IF_ERROR(s.segment->add(tracked->deformed, PositionCoding::kOnSurface).with_context(where));
      ++s.totals.tracked_frames;
      break;
  }
  s.open_ticks.push_back(ticks);
  ++s.totals.frames;
  s.totals.input_vertices += mesh.vertex_count();
  s.totals.input_bytes_estimate += ply_size_estimate(mesh);

  record.segment = s.totals.segments;
  record.role = d.role;
  record.reason = d.reason + tracking_note + retry_note + key_note + lone_note;
  record.milliseconds = milliseconds_since(t0);
  if (s.on_decision) s.on_decision(record);
  if (s.last_time && time_seconds > *s.last_time) s.last_interval = time_seconds - *s.last_time;
  s.last_time = time_seconds;
  // A full segment is written now, not when the next frame arrives: that is
  // the latency bound a live viewer waits for.
  if (s.machine.open_length() >= s.options.machine.max_segment_frames || s.next_frame_cannot_join(time_seconds)) {
    s.machine.finish();
    ULTRON_RETURN_IF_ERROR(s.close_segment());
  }
  return ok_status();
}

Status StreamEncoder::close_segment() {
  Impl& s = *impl_;
  if (s.finished) return invalid_argument("stream already finished");
  s.machine.finish();
  return s.close_segment();
}

size_t StreamEncoder::open_frames() const {
  // A segment still starting holds its key frame only.
  if (impl_->starting.valid()) return 1;
  return impl_->segment ? impl_->segment->frames() : 0;
}

Status StreamEncoder::wait_for_key_frame() {
  Impl& s = *impl_;
  return s.wait_for_segment();
}

Status StreamEncoder::finish() {
  Impl& s = *impl_;
  // Asked again, the answer is the same: a failed finish stays failed (QA).
  if (s.finished) return s.finish_status;
  s.finished = true;
  s.machine.finish();
  Status st = s.close_segment();
  // The index and footer go out even when the last segment failed, so that
  // everything written before stays indexed.
  Status closed = s.writer->close();
  s.totals.bytes_written = s.writer->bytes_written();
  s.finish_status = st.ok() ? closed : st;
  return s.finish_status;
}

void StreamEncoder::on_decision(std::function<void(const DecisionRecord&)> callback) { impl_->on_decision = std::move(callback); }
void StreamEncoder::on_segment(std::function<void(const SegmentWritten&)> callback) { impl_->on_segment = std::move(callback); }
const EncoderTotals& StreamEncoder::totals() const { return impl_->totals; }

}  // namespace ultron
