// ultron encode: frames in, a .ult out, a segment written as soon as it closes.
// The input is read on a thread of its own (FramePump) while this thread
// encodes, so a live producer's frames are time-stamped when they arrive.
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <charconv>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <filesystem>
#include <functional>
#include <optional>

#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "encode_io.h"
#include "stop_on_signals.h"
#include "ultron/frame_pump.h"
#include "ultron/stream_encoder.h"
#include "ultron/tracking.h"

namespace ultron::cli {
namespace {

using Clock = std::chrono::steady_clock;

// With --on-overflow drop: one warning at the first drop, then one per this many.
constexpr uint64_t kDropWarnEvery = 100;

struct EncodeOptions {
  std::vector<std::string> inputs;
  std::string output;
  int qp = 10, qt = 11, qn = 8, cl = 7;
  std::string grid = "frame";
  std::string max_segment;
  double fps = 0;  // 0 when not given
  std::string tracking_only_given;  // a "With --tolerance" option given (its name), for the check
  std::string log_decisions;
  std::string metadata;
  std::string tolerance;
  std::string key_error = "auto";
  std::string color_tolerance = "auto";
  int fit_rounds = TrackerOptions{}.fit_rounds;
  double tracked_lambda = CodecOptions{}.surface_lambda;
  size_t queue = 4;
  std::string on_overflow = "block";
  bool quiet = false;
};

// A finite number at the start of `text`, written plainly (no spaces, '+'
// or hex, not out of double's range: strtod took " 0.01", "0x1p-10" and
// turned "1e-400" into 0); `rest` is what follows it.
std::optional<double> leading_number(const std::string& text, std::string* rest) {
  double v = 0;
  const char* end = text.data() + text.size();
  const std::from_chars_result r = std::from_chars(text.data(), end, v, std::chars_format::general);
  if (r.ec != std::errc() || !std::isfinite(v)) return std::nullopt;
  *rest = std::string(r.ptr, end);
  return v;
}

// "0.0005" (RMS distance relative to the frame's bounding-box diagonal) or
// "72dB" (a PSNR floor, the same as 10^(-72/20)).
Result<double> parse_tolerance(const std::string& text) {
  std::string unit;
  const std::optional<double> v = leading_number(text, &unit);
  if (v && (unit == "dB" || unit == "db")) {
    if (!(*v > 0 && *v < 400)) return invalid_argument("in dB it is a PSNR from 0 to 400 dB (such as 70dB), not '" + text + "'");
    return std::pow(10.0, -*v / 20.0);
  }
  if (!v || !unit.empty() || !(*v > 0 && *v < 1))
    return invalid_argument("a distance relative to the bounding-box diagonal, more than 0 and less than 1 (such as 0.0005), "
                            "or a PSNR (such as 70dB), not '" + text + "'");
  return *v;
}

// "auto" or a distance relative to the bounding-box diagonal. Auto is half
// the tolerance, whole keys without one: on the six varying captures at
// --tolerance 0.00025, 0.0003 and 0.0005 all 18 encodes came out smaller
// than with whole keys (8-50%; README, "Results"), at most 0.84 dB lower.
Result<double> parse_key_error(const std::string& text, std::optional<double> tolerance) {
  if (text == "auto") return tolerance ? std::min(*tolerance / 2, kMaxKeyError) : 0.0;
  std::string rest;
  const std::optional<double> v = leading_number(text, &rest);
  if (!v || !rest.empty() || !(*v >= 0 && *v <= kMaxKeyError)) {
    char limit[32];
    std::snprintf(limit, sizeof limit, "%g", kMaxKeyError);
    return invalid_argument("--key-error is auto or a distance from 0 to " + std::string(limit) +
                            " relative to the bounding-box diagonal, not '" + text + "'");
  }
  return *v;
}

// "auto" (kDefaultColorTolerance), "off", a colour RMS relative to 255
// ("0.03") or a colour PSNR ("30dB"); none without a tolerance.
Result<std::optional<double>> parse_color_tolerance(const std::string& text, std::optional<double> tolerance) {
  if (!tolerance || text == "off") return std::optional<double>();
  if (text == "auto") return std::optional<double>(kDefaultColorTolerance);
  std::string unit;
  const std::optional<double> v = leading_number(text, &unit);
  if (v && (unit == "dB" || unit == "db") && *v > 0 && *v < 400) return std::optional<double>(std::pow(10.0, -*v / 20.0));
  if (v && unit.empty() && *v > 0 && *v < 1) return std::optional<double>(*v);
  return invalid_argument("--color-tolerance is auto, off, a colour RMS relative to 255 (more than 0 and less than 1, "
                          "such as 0.03) or a colour PSNR (such as 30dB), not '" + text + "'");
}

// "30" (frames) or "1.5s" (seconds).
Status parse_max_segment(const std::string& text, double fps, MachineOptions* m) {
  if (text.empty()) {
    m->max_segment_frames = static_cast<uint32_t>(std::max(1.0, std::round(fps)));
    return ok_status();
  }
  std::string unit;
  const double v = leading_number(text, &unit).value_or(0);
  if (!(v > 0) || (unit != "" && unit != "s"))
    return invalid_argument("--max-segment takes a number of frames (30) or seconds (1.5s), not '" + text + "'");
  if (unit == "s") {
    // A frame bound still applies (65536), so beyond a day a seconds bound
    // only pretends to be one.
    if (!(v <= 86400)) return invalid_argument("--max-segment seconds must be at most 86400, not '" + text + "'");
    m->max_segment_seconds = v;
    m->max_segment_frames = 1u << 16;
  } else {
    if (v != std::floor(v) || v > 65536) return invalid_argument("--max-segment frames must be an integer up to 65536");
    m->max_segment_frames = static_cast<uint32_t>(v);
  }
  return ok_status();
}

// When a frame happened: its own time, else --fps (and files) give i / fps,
// else (a live stream) its arrival, counted from the first frame's.
struct Timing {
  double fps = 30;
  bool fixed_rate = false;
  std::optional<Clock::time_point> first_arrival;
  std::optional<double> last_own;  // the previous frame's own time
  bool warned = false;
  double of(const PumpedFrame& f, bool* arrival) {
    *arrival = false;
    if (f.frame.time_seconds) {
      // The encoder keeps times non-decreasing without a word; a producer's
      // clock that repeats or goes back should hear of it once (repeated
      // times also hold a --max-segment seconds bound open).
      const double t = *f.frame.time_seconds;
      if (last_own && t <= *last_own && !warned) {
        std::fprintf(stderr,
                     "ultron encode: warning: %s: time %g s is not after the previous frame's (%g s); times are kept "
                     "non-decreasing (warned once)\n",
                     printable(f.frame.name).c_str(), t, *last_own);
        warned = true;
      }
      last_own = t;
      return t;
    }
    if (fixed_rate) return double(f.sequence) / fps;
    *arrival = true;
    if (!first_arrival) first_arrival = f.arrival;
    return std::chrono::duration<double>(f.arrival - *first_arrival).count();
  }
};

// Frames from the pump into the encoder until the input ends. Arrival-time
// segments with a seconds bound are closed when the bound has passed since
// their first frame arrived, even if no frame comes: a later frame could not
// have joined them anyway, and the viewer gets the segment now.
// The output files are created once the first frame is in (EncodeOutput).
Status encode_stream(FramePump& pump, StreamEncoder& enc, const EncodeOutput& out,
                     const std::function<Status()>& open_outputs, Timing& timing, std::optional<double> seconds_bound) {
  std::optional<Clock::time_point> close_at;
  bool first = true;
  for (;;) {
    PumpedFrame f;
    const FramePump::Wait w = pump.next(&f, close_at.value_or(Clock::time_point::max()));
    if (w == FramePump::Wait::kTimeout) {
      close_at.reset();
      ULTRON_RETURN_IF_ERROR(as_data_error(enc.close_segment()));
      continue;
    }
    if (w == FramePump::Wait::kEnd) {
      Status end = pump.end_status();
      return end.code() == ErrorCode::kCancelled ? ok_status() : end;
    }
    bool by_arrival = false;
    const double t = timing.of(f, &by_arrival);
    if (Status added = enc.add_frame(f.frame.mesh, t); !added.ok()) {
      // A write that failed (a consumer gone) is the output's error, not the frame's.
      if (!out.write_failure().ok()) return out.write_failure();
      return as_data_error(added).with_context(f.frame.name);
    }
    // The first key frame is coded on the other core: the outputs are not
    // created before it is known to code (a frame whose triangles all fall
    // together on the grid fails only there).
    if (first) ULTRON_RETURN_IF_ERROR(as_data_error(enc.wait_for_key_frame()).with_context(f.frame.name));
    first = false;
    ULTRON_RETURN_IF_ERROR(open_outputs());
    if (enc.open_frames() == 0) close_at.reset();
    else if (enc.open_frames() == 1 && by_arrival && seconds_bound)
      close_at = f.arrival + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(*seconds_bound));
  }
}

void print_summary(const EncoderTotals& t, const FramePump& pump, double seconds, bool signalled) {
  const double bpvf = t.input_vertices ? 8.0 * double(t.bytes_written) / double(t.input_vertices) : 0;
  std::string dropped;
  if (pump.dropped() > 0)
    dropped = ", " + std::to_string(pump.dropped()) + " of " + std::to_string(pump.frames_read()) +
              " frames dropped (queue full)";
  std::fprintf(stderr,
               "encoded %llu frames in %llu segments (%llu key frames, %llu tracked): %llu bytes, %.3f bits/vertex/frame, "
               "%.1fx smaller than binary PLY, %.2f s (%.1f frames/s)%s%s\n",
               (unsigned long long)t.frames, (unsigned long long)t.segments, (unsigned long long)t.key_frames,
               (unsigned long long)t.tracked_frames, (unsigned long long)t.bytes_written, bpvf,
               t.bytes_written ? double(t.input_bytes_estimate) / double(t.bytes_written) : 0.0, seconds,
               seconds > 0 ? double(t.frames) / seconds : 0.0, dropped.c_str(), signalled ? " (stopped by signal)" : "");
}

int run_encode(const EncodeOptions& o) {
  StreamEncoderOptions options;
  options.codec.position_bits = o.qp;
  options.codec.uv_bits = o.qt;
  options.codec.normal_bits = o.qn;
  options.codec.compression_level = o.cl;
  options.codec.surface_lambda = o.tracked_lambda;
  if (o.grid == "segment") options.codec.grid = GridMode::kSegmentBox;
  else if (o.grid != "frame") return report(invalid_argument("--grid is frame or segment, not '" + o.grid + "'"));
  const double fps = o.fps > 0 ? o.fps : 30.0;
  if (Status s = parse_max_segment(o.max_segment, fps, &options.machine); !s.ok()) return report(s);
  if (o.fps > 0) options.frame_interval_seconds = 1.0 / o.fps;
  if (!o.metadata.empty()) {
    // format-spec/ult.md §7: a writer should write one JSON object per chunk.
    if (json_depth(o.metadata) > kMaxMetadataDepth)
      return report(invalid_argument("--metadata nests deeper than " + std::to_string(kMaxMetadataDepth) + " levels"));
    const nlohmann::json metadata = nlohmann::json::parse(o.metadata, nullptr, false);
    if (metadata.is_discarded() || !metadata.is_object())
      return report(invalid_argument("--metadata is one JSON object, e.g. '{\"source\": \"rig 2\"}'"));
  }
  options.metadata_json = o.metadata;
  // Like --key-error: without tracking they would be silently ignored (QA).
  if (o.tolerance.empty() && !o.tracking_only_given.empty())
    return report(invalid_argument(o.tracking_only_given + " needs --tolerance: it is about tracked frames"));
  std::unique_ptr<MeshTracker> tracker;
  if (!o.tolerance.empty()) {
    auto tol = parse_tolerance(o.tolerance);
    if (!tol.ok()) return report(tol.status().with_context("--tolerance"));
    options.machine.tolerance = *tol;
    TrackerOptions tracking;
    tracking.fit_rounds = o.fit_rounds;
    tracking.measure_exactly_over = *tol;
    tracker = std::make_unique<MeshTracker>(tracking);
  }
  auto color_tolerance = parse_color_tolerance(o.color_tolerance, options.machine.tolerance);
  if (!color_tolerance.ok()) return report(color_tolerance.status());
  options.machine.color_tolerance = *color_tolerance;
  auto key_error = parse_key_error(o.key_error, options.machine.tolerance);
  if (!key_error.ok()) return report(key_error.status());
  options.key_error = *key_error;
  FramePumpOptions pumping;
  pumping.queue_frames = o.queue;
  if (o.on_overflow == "drop") pumping.overflow = OverflowPolicy::kDrop;
  else if (o.on_overflow != "block") return report(invalid_argument("--on-overflow is block or drop, not '" + o.on_overflow + "'"));
  pumping.on_drop = [](uint64_t dropped) {
    if (dropped == 1 || dropped % kDropWarnEvery == 0)
      std::fprintf(stderr, "ultron encode: warning: %llu frame(s) dropped so far: frames arrive faster than they are encoded\n",
                   (unsigned long long)dropped);
  };

  StopSignal& stop = stop_on_signals();
  auto input = open_encode_input(o.inputs, stop);
  if (!input.ok()) return report(input.status());
  // Files wait for the encoder: dropping would lose frames nothing was
  // hurrying (QA: 14 of 40 dropped, exit 0), stdin redirected from one too.
  struct stat in_st;
  const bool stdin_is_file = o.inputs.size() == 1 && o.inputs[0] == "-" && ::fstat(STDIN_FILENO, &in_st) == 0 &&
                             S_ISREG(in_st.st_mode);
  if (pumping.overflow == OverflowPolicy::kDrop && (!input->live || stdin_is_file))
    return report(invalid_argument("--on-overflow drop is for live inputs (a pipe, TCP); frame files wait for the encoder"));
  if (Status s = check_output_is_not_input(o.output, o.inputs); !s.ok()) return report(s);
  if (o.log_decisions == "-" && o.output == "-")
    return report(invalid_argument("--log-decisions - and -o - would both write to stdout"));
  if (!o.log_decisions.empty()) {
    if (o.log_decisions != "-") {
      if (Status s = check_output_is_not_input(o.log_decisions, o.inputs, "--log-decisions"); !s.ok()) return report(s);
    }
    // "-" is stdout, which /dev/stdout (or /proc/self/fd/1) names too (QA:
    // -o - --log-decisions /dev/stdout wrote the log into the .ult).
    auto file_of = [](const std::string& name) { return name == "-" ? std::string("/dev/stdout") : name; };
    std::error_code e1, e2;  // paths that do not exist yet compare by their names made absolute
    const std::filesystem::path log_path = std::filesystem::weakly_canonical(std::filesystem::absolute(file_of(o.log_decisions), e1), e1);
    const std::filesystem::path out_path = std::filesystem::weakly_canonical(std::filesystem::absolute(file_of(o.output), e2), e2);
    if (same_file(file_of(o.log_decisions), file_of(o.output)) || (!e1 && !e2 && log_path == out_path))
      return report(invalid_argument("--log-decisions " + o.log_decisions + " and -o " + o.output + " are the same file"));
  }
  auto sink = EncodeOutput::open_spec(o.output);
  if (!sink.ok()) return report(sink.status());
  // The decision log is created with the .ult, so that a run that fails
  // before it leaves both as they were.
  std::unique_ptr<EncodeOutput> log;
  if (!o.log_decisions.empty()) {
    auto opened = EncodeOutput::open_log(o.log_decisions);
    if (!opened.ok()) return report(opened.status().with_context("--log-decisions"));
    log = std::move(*opened);
    const std::string header = "frame\tsegment\trole\treason\tdistortion\titerations\tms\tcolor_distortion\n";
    (void)log->write(reinterpret_cast<const uint8_t*>(header.data()), header.size());  // held until open()
  }
  const auto open_outputs = [&]() -> Status {
    // The log first: should it fail, the .ult, worth more, is still as it was.
    if (log) ULTRON_RETURN_IF_ERROR(log->open().with_context("--log-decisions"));
    ULTRON_RETURN_IF_ERROR((*sink)->open());
    // A line the log could not take (it remembers the first).
    return log ? log->write_failure().with_context("--log-decisions") : ok_status();
  };

  auto encoder = StreamEncoder::create(**sink, options, tracker.get());
  if (!encoder.ok()) return report(encoder.status());
  // A live input's stream replaces the file now, header first, as a viewer
  // following it (decode --follow, ultron-server) expects; frames read from
  // files (which come at once) and from tcp-connect wait for the first one.
  if (input->open_output_at_once)
    if (Status s = open_outputs(); !s.ok()) return report(s);
  StreamEncoder& enc = **encoder;
  if (log) {
    enc.on_decision([&](const DecisionRecord& r) {
      char ms[32];
      std::snprintf(ms, sizeof ms, "%.3f", r.milliseconds);
      // The reason's notes can be long: no fixed buffer to cut the line.
      const std::string line = std::to_string(r.frame) + '\t' + std::to_string(r.segment) + '\t' + role_name(r.role) +
                               '\t' + r.reason + '\t' + (r.distortion ? std::to_string(*r.distortion) : "-") + '\t' +
                               std::to_string(r.registration_iterations) + '\t' + ms + '\t' +
                               (r.color_distortion ? std::to_string(*r.color_distortion) : "-") + '\n';
      (void)log->write(reinterpret_cast<const uint8_t*>(line.data()), line.size());  // failure: open_outputs says it
    });
  }
  if (!o.quiet) {
    enc.on_segment([](const SegmentWritten& s) {
      std::fprintf(stderr, "segment %llu: frames %llu-%llu, %u key vertices, %zu bytes (%.1f ms)\n",
                   (unsigned long long)s.number, (unsigned long long)s.first_frame,
                   (unsigned long long)(s.first_frame + s.frames - 1), s.stats.key_vertices, s.bytes,
                   s.encode_milliseconds);
    });
  }

  const auto start = Clock::now();
  Timing timing;
  timing.fps = fps;
  timing.fixed_rate = o.fps > 0 || !input->live;
  FramePump pump(std::move(input->frames), pumping, stop);
  const Status failure = encode_stream(pump, enc, **sink, open_outputs, timing, options.machine.max_segment_seconds);
  // Whatever stopped the input, what was read is closed and indexed.
  Status closed = enc.finish();
  const double seconds = std::chrono::duration<double>(Clock::now() - start).count();
  const EncoderTotals& t = enc.totals();
  // Nothing written, nothing to sum up: the error says what happened.
  if (!o.quiet && t.segments > 0) print_summary(t, pump, seconds, stopped_by_signal());
  if (!failure.ok()) return report(failure);
  if (!closed.ok()) return report(as_data_error(closed));
  if (t.frames == 0) return report_error("no frames in the input");
  return 0;
}

}  // namespace

void register_encode(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<EncodeOptions>();
  CLI::App* c = root.add_subcommand("encode", "Encode a mesh sequence into a .ult stream");
  c->add_option("-i,--input", o->inputs,
                 "Frames: directory, pattern (frame_%05d.ply), files, - (PLY stream on stdin), tcp://HOST:PORT (listen "
                 "for a producer) or tcp-connect://HOST:PORT")
      ->required()
      ->check(a_path());
  c->add_option("-o,--output", o->output, "Output .ult file, - for stdout, or tcp://HOST:PORT (connect to a listener)")
      ->required()
      ->check(a_path());
  c->add_option("--qp", o->qp, "Position quantization bits (as draco_encoder -qp)")->capture_default_str()->transform(integer_in(1, 20));
  c->add_option("--qt", o->qt, "Texture coordinate quantization bits")->capture_default_str()->transform(integer_in(1, kMaxUvBits));
  c->add_option("--qn", o->qn, "Normal quantization bits")->capture_default_str()->transform(integer_in(2, 16));
  c->add_option("--cl", o->cl, "Draco compression level of key frames (0-10)")->capture_default_str()->transform(integer_in(0, 10));
  c->add_option("--grid", o->grid, "frame: step of per-frame Draco at --qp (finest frame); segment: --qp bits over the segment's box")
      ->capture_default_str();
  c->add_option("--max-segment", o->max_segment, "Longest segment: frames (30) or seconds (1.5s); default one second of frames");
  c->add_option("--fps", o->fps, "Frame rate for frames without a time (default 30; streams default to arrival time)")
                         ->check(number_in(kMinFps, kMaxFps, "a frame rate"));
  c->add_option("--tolerance", o->tolerance,
                "Track frames of other connectivity: accept the deformed key frame when its error is at most this "
                "(relative to the bounding-box diagonal, e.g. 0.0005, or the same as a PSNR, e.g. 70dB; "
                "the grid's quantization comes on top)")
      // An empty value (an unset variable) would silently mean no tracking (QA).
      ->check(parsed_by(parse_tolerance, "TOL"));
  c->add_option("--key-error", o->key_error,
                "With --tolerance: simplify key frames onto their own vertices while the estimated deviation stays within "
                "this distance (relative to the bounding-box diagonal, e.g. 0.00015; 0: keep them whole; auto: half the "
                "tolerance)")
      ->capture_default_str();
  CLI::Option* color_tolerance = c->add_option("--color-tolerance", o->color_tolerance,
                "With --tolerance, for frames with colours: also hold tracked frames to this colour error (RMS relative "
                "to 255, e.g. 0.03, or a colour PSNR, e.g. 30dB; auto: 30dB; off: colours not held)")
      ->capture_default_str();
  CLI::Option* fit_rounds = c->add_option("--fit-rounds", o->fit_rounds,
                 "With --tolerance: least-squares fits of each tracked frame to the real one (0: one cheaper pull step)")
      ->capture_default_str()
      ->transform(integer_in(0, 8));
  CLI::Option* tracked_lambda = c->add_option("--tracked-lambda", o->tracked_lambda,
                "With --tolerance: coding of tracked frames, bits worth one square grid step of error along the "
                "surface normal (larger: closer, more bytes; 0: every coordinate on its own grid cell)")
      ->capture_default_str()
      ->check(number_in(0, 1e6));
  c->add_option("--log-decisions", o->log_decisions, "Write one line per frame: why it is a key frame or not (- for stdout)")
      ->check(a_path());
  c->add_option("--metadata", o->metadata, "JSON stored in a metadata chunk (source, rig, licence...)");
  c->add_option("--queue", o->queue, "Frames read ahead of the encoder, at most")->capture_default_str()->transform(integer_in(1, 1024));
  c->add_option("--on-overflow", o->on_overflow, "When the queue is full: block (slow the producer down) or drop (count and warn)")
      ->capture_default_str();
  c->add_flag("-q,--quiet", o->quiet, "No progress or summary on stderr");
  c->callback([o, color_tolerance, fit_rounds, tracked_lambda, &exit_code] {
    if (color_tolerance->count() > 0) o->tracking_only_given = "--color-tolerance";
    if (fit_rounds->count() > 0) o->tracking_only_given = "--fit-rounds";
    if (tracked_lambda->count() > 0) o->tracking_only_given = "--tracked-lambda";
    exit_code = run_encode(*o);
  });
}

}  // namespace ultron::cli
