// ultron encode: frames in, a .ult out, a segment written as soon as it closes.
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <csignal>
#include <cmath>
#include <cstdio>
#include <fstream>

#include "cli_util.h"
#include "ultron/frame_source.h"
#include "ultron/stream_encoder.h"
#include "ultron/tracking.h"

namespace ultron::cli {
namespace {

std::atomic<bool> g_stop{false};
void request_stop(int) { g_stop = true; }

struct EncodeOptions {
  std::vector<std::string> inputs;
  std::string output;
  int qp = 10, qt = 11, qn = 8, cl = 7;
  std::string grid = "frame";
  std::string max_segment;
  double fps = 0;
  std::string log_decisions;
  std::string metadata;
  std::string tolerance;
  bool quiet = false;
};

// "0.0005" (RMS distance relative to the frame's bounding-box diagonal) or
// "72dB" (a PSNR floor, the same as 10^(-72/20)).
Result<double> parse_tolerance(const std::string& text) {
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const std::string unit = end ? std::string(end) : "";
  if (unit == "dB" || unit == "db") {
    if (!(v > 0 && v < 400)) return invalid_argument("--tolerance in dB must be a PSNR floor such as 70dB");
    return std::pow(10.0, -v / 20.0);
  }
  if (!unit.empty() || !(v > 0 && v < 1))
    return invalid_argument("--tolerance is a distance relative to the bounding-box diagonal (0.0005) or a PSNR floor (70dB), not '" + text + "'");
  return v;
}

// "30" (frames) or "1.5s" (seconds).
Status parse_max_segment(const std::string& text, double fps, MachineOptions* m) {
  if (text.empty()) {
    m->max_segment_frames = static_cast<uint32_t>(std::max(1.0, std::round(fps)));
    return ok_status();
  }
  char* end = nullptr;
  const double v = std::strtod(text.c_str(), &end);
  const std::string unit = end ? std::string(end) : "";
  if (!(v > 0) || (unit != "" && unit != "s"))
    return invalid_argument("--max-segment takes a number of frames (30) or seconds (1.5s), not '" + text + "'");
  if (unit == "s") {
    m->max_segment_seconds = v;
    m->max_segment_frames = 1u << 16;
  } else {
    if (v != std::floor(v) || v > 65536) return invalid_argument("--max-segment frames must be an integer up to 65536");
    m->max_segment_frames = static_cast<uint32_t>(v);
  }
  return ok_status();
}

int run_encode(const EncodeOptions& o) {
  StreamEncoderOptions options;
  options.codec.position_bits = o.qp;
  options.codec.uv_bits = o.qt;
  options.codec.normal_bits = o.qn;
  options.codec.compression_level = o.cl;
  if (o.grid == "segment") options.codec.grid = GridMode::kSegmentBox;
  else if (o.grid != "frame") return report(invalid_argument("--grid is frame or segment, not '" + o.grid + "'"));
  const double fps = o.fps > 0 ? o.fps : 30.0;
  if (Status s = parse_max_segment(o.max_segment, fps, &options.machine); !s.ok()) return report(s);
  options.metadata_json = o.metadata;
  std::unique_ptr<MeshTracker> tracker;
  if (!o.tolerance.empty()) {
    auto tol = parse_tolerance(o.tolerance);
    if (!tol.ok()) return report(tol.status());
    options.machine.tolerance = *tol;
    tracker = std::make_unique<MeshTracker>();
  }

  auto source = open_frame_source(o.inputs);
  if (!source.ok()) return report(source.status());
  const bool is_stream = o.inputs.size() == 1 && o.inputs[0] == "-";

  std::unique_ptr<ByteSink> sink;
  if (o.output == "-") {
    if (isatty(STDOUT_FILENO)) return report(invalid_argument("refusing to write a .ult to a terminal; use -o FILE"));
    sink = std::make_unique<FdByteSink>(STDOUT_FILENO, "stdout");
  } else {
    auto file = create_file_sink(o.output);
    if (!file.ok()) return report(file.status());
    sink = std::move(*file);
  }
  std::unique_ptr<std::ofstream> log;
  if (!o.log_decisions.empty()) {
    log = std::make_unique<std::ofstream>(o.log_decisions);
    if (!*log) return report(io_error(o.log_decisions + ": cannot create"));
    *log << "frame\tsegment\trole\treason\tdistortion\titerations\tms\n";
  }

  auto encoder = StreamEncoder::create(*sink, options, tracker.get());
  if (!encoder.ok()) return report(encoder.status());
  StreamEncoder& enc = **encoder;
  if (log) {
    enc.on_decision([&](const DecisionRecord& r) {
      char line[512];
      std::snprintf(line, sizeof line, "%llu\t%llu\t%s\t%s\t%s\t%d\t%.3f\n", (unsigned long long)r.frame,
                    (unsigned long long)r.segment, role_name(r.role), r.reason.c_str(),
                    r.distortion ? std::to_string(*r.distortion).c_str() : "-", r.registration_iterations,
                    r.milliseconds);
      *log << line << std::flush;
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

  std::signal(SIGINT, request_stop);
  std::signal(SIGTERM, request_stop);
  const auto start = std::chrono::steady_clock::now();
  Status failure;
  uint64_t index = 0;
  while (!g_stop) {
    auto frame = (*source)->next();
    if (!frame.ok()) {
      failure = frame.status();
      break;
    }
    if (!*frame) break;
    double t;
    if ((*frame)->time_seconds) t = *(*frame)->time_seconds;
    else if (o.fps > 0 || !is_stream) t = double(index) / fps;
    else t = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
    Status s = enc.add_frame((*frame)->mesh, t);
    if (!s.ok()) {
      failure = s.with_context((*frame)->name);
      break;
    }
    ++index;
  }
  // Whatever stopped the input, what was read is closed and indexed.
  Status closed = enc.finish();
  const double seconds = std::chrono::duration<double>(std::chrono::steady_clock::now() - start).count();
  const EncoderTotals& t = enc.totals();
  if (!o.quiet) {
    const double bpvf = t.input_vertices ? 8.0 * double(t.bytes_written) / double(t.input_vertices) : 0;
    std::fprintf(stderr,
                 "encoded %llu frames in %llu segments (%llu key frames, %llu tracked): %llu bytes, %.3f bits/vertex/frame, "
                 "%.1fx smaller than binary PLY, %.2f s (%.1f frames/s)%s\n",
                 (unsigned long long)t.frames, (unsigned long long)t.segments, (unsigned long long)t.key_frames,
                 (unsigned long long)t.tracked_frames, (unsigned long long)t.bytes_written, bpvf,
                 t.bytes_written ? double(t.input_bytes_estimate) / double(t.bytes_written) : 0.0, seconds,
                 seconds > 0 ? double(t.frames) / seconds : 0.0, g_stop ? " (stopped by signal)" : "");
  }
  if (!failure.ok()) return report(failure);
  if (!closed.ok()) return report(closed);
  if (t.frames == 0) return report_error("no frames in the input");
  return 0;
}

}  // namespace

void register_encode(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<EncodeOptions>();
  CLI::App* c = root.add_subcommand("encode", "Encode a mesh sequence into a .ult stream");
  c->add_option("-i,--input", o->inputs, "Frames: directory, pattern (frame_%05d.ply), files, or - (PLY stream on stdin)")
      ->required();
  c->add_option("-o,--output", o->output, "Output .ult file, or - for stdout")->required();
  c->add_option("--qp", o->qp, "Position quantization bits (as draco_encoder -qp)")->capture_default_str()->check(CLI::Range(1, 20));
  c->add_option("--qt", o->qt, "Texture coordinate quantization bits")->capture_default_str()->check(CLI::Range(1, 30));
  c->add_option("--qn", o->qn, "Normal quantization bits")->capture_default_str()->check(CLI::Range(2, 16));
  c->add_option("--cl", o->cl, "Draco compression level of key frames (0-10)")->capture_default_str()->check(CLI::Range(0, 10));
  c->add_option("--grid", o->grid, "frame: step of per-frame Draco at --qp (finest frame); segment: --qp bits over the segment's box")
      ->capture_default_str();
  c->add_option("--max-segment", o->max_segment, "Longest segment: frames (30) or seconds (1.5s); default one second of frames");
  c->add_option("--fps", o->fps, "Frame rate for frames without a time (default 30; streams default to arrival time)");
  c->add_option("--tolerance", o->tolerance,
                "Track frames of other connectivity: accept the deformed key frame when its error is at most this "
                "(relative to the bounding-box diagonal, e.g. 0.0005, or a PSNR floor, e.g. 70dB)");
  c->add_option("--log-decisions", o->log_decisions, "Write one line per frame: why it is a key frame or not");
  c->add_option("--metadata", o->metadata, "JSON stored in a metadata chunk (source, rig, licence...)");
  c->add_flag("-q,--quiet", o->quiet, "No progress or summary on stderr");
  c->callback([o, &exit_code] { exit_code = run_encode(*o); });
}

}  // namespace ultron::cli
