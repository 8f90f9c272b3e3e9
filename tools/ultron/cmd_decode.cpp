// ultron decode: a .ult (file, stdin, or a file still being written) to frames.
#include <fcntl.h>
#include <poll.h>
#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <optional>
#include <thread>

#include "cli_util.h"
#include "http_client.h"
#include "http_ult_source.h"
#include "stop_on_signals.h"
#include "ultron/byte_source.h"
#include "ultron/decoder.h"
#include "ultron/frame_sink.h"

namespace ultron::cli {
namespace {

struct DecodeOptions {
  std::string input;
  std::string output;
  std::string segments;
  std::string frames;
  uint64_t from_segment = 0;
  bool follow = false;
  double idle_timeout = 0;
  bool ascii = false;
  bool quiet = false;
};

struct Selection {
  Range segments{0, std::nullopt};
  Range frames{0, std::nullopt};
  uint64_t from_segment = 0;
  bool wants_segment(uint64_t number, uint64_t first_frame, uint32_t count) const {
    if (number < from_segment || !segments.contains(number)) return false;
    const uint64_t last = first_frame + count - 1;
    return last >= frames.first && (!frames.last || first_frame <= *frames.last);
  }
};

// Frames out as their segment is decoded; the first problem is kept for the exit status.
struct Writer {
  Writer(FrameSink& to, const Selection& wanted, bool errors_only) : sink(to), selection(wanted), quiet(errors_only) {}
  FrameSink& sink;
  const Selection& selection;
  uint64_t written = 0;
  Status first_problem;
  // Chained streams (`cat a.ult b.ult |`) each number their frames from 0: a
  // frame number that goes back starts a new stream, whose frames follow the
  // last one written rather than overwrite the first stream's.
  std::optional<uint64_t> last_index;
  uint64_t offset = 0;
  bool quiet = false;  // errors only on stderr
  Status write(const DecodedFrame& f) {
    if (last_index && f.index + offset <= *last_index) {
      offset = *last_index + 1 - f.index;
      if (!quiet)
        std::fprintf(stderr, "ultron decode: another stream begins (chained streams): its frame %llu is frame %llu here\n",
                     static_cast<unsigned long long>(f.index), static_cast<unsigned long long>(f.index + offset));
    }
    // Selected by the number it is written under (segments: each stream's own).
    const uint64_t index = f.index + offset;
    last_index = index;
    saw(f.segment, index);
    if (!selection.wants_segment(f.segment, index, 1)) return ok_status();
    ULTRON_RETURN_IF_ERROR(sink.write(index, f.mesh, f.time_seconds));
    ++written;
    return ok_status();
  }
  void problem(const Status& s) {
    std::fprintf(stderr, "ultron: %s\n", printable(s.message()).c_str());
    if (first_problem.ok()) first_problem = s;
  }
  // The input went as far as the selection's end (--segments A:B, --frames
  // A:B): nothing selected can be missing, footer or not.
  std::optional<uint64_t> last_segment_seen, last_frame_seen;
  void saw(uint64_t segment, uint64_t last_frame) {
    last_segment_seen = std::max(last_segment_seen.value_or(0), segment);
    last_frame_seen = std::max(last_frame_seen.value_or(0), last_frame);
  }
  bool selection_complete() const {
    const Range& s = selection.segments;
    const Range& f = selection.frames;
    return (s.last && last_segment_seen && *last_segment_seen >= *s.last) ||
           (f.last && last_frame_seen && *last_frame_seen >= *f.last);
  }
  // Whether a missing footer is still news: nothing said already why the
  // input ended, and something selected may be missing.
  bool footer_matters() const { return first_problem.ok() && !selection_complete(); }
};

int decode_file(const DecodeOptions& o, Writer& w) {
  DecoderOptions options;
  auto reader = SegmentReader::open(o.input, options);
  if (!reader.ok()) return report(about_file(o.input, reader.status()));
  const auto& segs = (*reader)->container().segments();
  // Where the segment holding the selection's end (segment B of --segments
  // A:B, the one with frame B of --frames A:B) ends, when it was found: damage
  // past it cannot hold a selected frame, so it is a note, not a failure (QA:
  // a torn chunk after the selected segments made the decode exit 1). A
  // selected segment that is damaged is not found, and nothing is excused.
  auto end_of = [&](auto&& holds) -> std::optional<uint64_t> {
    for (const IndexEntry& e : segs)
      if (holds(e)) return e.offset + e.size;
    return std::nullopt;
  };
  const std::optional<uint64_t>& last_segment = w.selection.segments.last;
  const std::optional<uint64_t>& last_frame = w.selection.frames.last;
  const std::optional<uint64_t> segment_end =
      last_segment ? end_of([&](const IndexEntry& e) { return e.number == *last_segment; }) : uint64_t{0};
  const std::optional<uint64_t> frame_end =
      last_frame ? end_of([&](const IndexEntry& e) {
        return e.first_frame <= *last_frame && *last_frame - e.first_frame < e.frame_count;
      })
                 : uint64_t{0};
  std::optional<uint64_t> selection_end;
  if ((last_segment || last_frame) && segment_end && frame_end) selection_end = std::max(*segment_end, *frame_end);
  for (const IndexEntry& e : segs) w.saw(e.number, e.first_frame + e.frame_count - 1);
  for (const ChunkProblem& p : (*reader)->container().problems()) {
    if (selection_end && p.offset >= *selection_end) {
      if (!o.quiet) std::fprintf(stderr, "ultron decode: past the selected segments: %s: %s\n", o.input.c_str(), printable(p.message).c_str());
      continue;
    }
    w.problem(corrupt(o.input + ": " + p.message));
  }
  for (size_t i = 0; i < segs.size(); ++i) {
    if (!w.selection.wants_segment(segs[i].number, segs[i].first_frame, segs[i].frame_count)) continue;
    auto frames = (*reader)->decode(i);
    if (!frames.ok()) {
      w.problem(frames.status().with_context(o.input));
      continue;
    }
    for (const DecodedFrame& f : *frames) {
      Status s = w.write(f);
      if (!s.ok()) return report(s);
    }
  }
  if (!(*reader)->container().has_footer() && w.footer_matters()) w.problem(not_closed(o.input, "written"));
  return 0;
}

// The last bytes read from a followed file, to tell whether they are still there.
struct Seal {
  uint8_t bytes[8];
  size_t size = 0;
  void after(const uint8_t* data, size_t n) {
    if (n >= sizeof bytes) {
      std::memcpy(bytes, data + n - sizeof bytes, sizeof bytes);
      size = sizeof bytes;
      return;
    }
    const size_t keep = std::min(size, sizeof bytes - n);  // of the bytes before
    std::memmove(bytes, bytes + size - keep, keep);
    std::memcpy(bytes + keep, data, n);
    size = keep + n;
  }
};

// Has the followed file been rewritten since `*bytes_read` of its bytes were
// read: shorter than that now, the last bytes read no longer there (it grew
// again past them), or its path a new file? Then reading starts again at its
// byte 0 (from the new file, which replaces *fd and *in).
Result<bool> follow_rewritten(const DecodeOptions& o, int* fd, uint64_t* bytes_read, Seal* seal,
                              std::unique_ptr<FdByteSource>* in) {
  struct stat now, named;
  if (::fstat(*fd, &now) != 0) return io_error(o.input + ": " + std::strerror(errno));
  const bool replaced =
      ::stat(o.input.c_str(), &named) == 0 && (named.st_ino != now.st_ino || named.st_dev != now.st_dev);
  bool rewritten = uint64_t(now.st_size) < *bytes_read;
  if (!replaced && !rewritten && seal->size > 0) {
    uint8_t there[sizeof seal->bytes];
    const ssize_t got = ::pread(*fd, there, seal->size, off_t(*bytes_read - seal->size));
    rewritten = got != ssize_t(seal->size) || std::memcmp(there, seal->bytes, seal->size) != 0;
  }
  if (!replaced && !rewritten) return false;
  if (replaced) {
    // As at the start: a file or a FIFO is followed, nothing else.
    if (!S_ISREG(named.st_mode) && !S_ISFIFO(named.st_mode))
      return invalid_argument(o.input + " was replaced by something that is not a regular file");
    const int again = ::open(o.input.c_str(), O_RDONLY | O_CLOEXEC);
    if (again < 0) return false;  // gone again: keep waiting on the old one
    in->reset();
    ::close(*fd);
    *fd = again;
    *in = std::make_unique<FdByteSource>(*fd, o.input, false, &stop_on_signals());
  } else if (::lseek(*fd, 0, SEEK_SET) != 0) {
    return io_error(o.input + ": cannot read it again from its start (" + std::strerror(errno) + ")");
  }
  if (!o.quiet)
    std::fprintf(stderr, "ultron decode: %s was %s after %llu bytes: following the new stream from its start\n",
                 o.input.c_str(), replaced ? "replaced" : "rewritten", (unsigned long long)*bytes_read);
  *bytes_read = 0;
  seal->size = 0;
  return true;
}

// A stream (stdin) or a file still growing (--follow): bytes are fed as they
// come, frames are written as soon as their segment is complete.
int decode_stream(const DecodeOptions& o, Writer& w) {
  const StopSignal& stop = stop_on_signals();
  int fd = STDIN_FILENO;
  if (o.input != "-") {
    // A followed file may not be there yet: encode creates its output with
    // the first frame (from a file input) and a live viewer may start first.
    const auto since = std::chrono::steady_clock::now();
    for (;;) {
      errno = 0;
      fd = ::open(o.input.c_str(), O_RDONLY | O_CLOEXEC);
      if (fd >= 0 || errno != ENOENT || !o.follow || stop.requested()) break;
      if (o.idle_timeout > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - since).count() > o.idle_timeout)
        break;
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
    }
    if (fd < 0) {
      if (stop.requested()) return 0;
      return report(io_error(o.input + ": cannot open"));
    }
  }
  struct stat st;
  const bool stated = ::fstat(fd, &st) == 0;
  // A file that grows or a pipe; a directory or a device would only fail on
  // its first read, in three lines (QA), where the file path says one.
  if (o.input != "-" && stated && !S_ISREG(st.st_mode) && !S_ISFIFO(st.st_mode)) {
    ::close(fd);
    return report(invalid_argument(o.input + " is not a regular file"));
  }
  // A pipe's or socket's end is final, --follow or not: only a file can grow
  // after it (stdin redirected from one included).
  const bool can_grow = stated && S_ISREG(st.st_mode);
  DecoderOptions options;
  options.from_segment = w.selection.from_segment;
  auto decoder = std::make_unique<StreamingDecoder>(options);
  const std::string name = o.input == "-" ? "stdin" : o.input;
  // The decoder's problems and frames so far out; a frame that cannot be written is the error.
  auto drain = [&]() -> Status {
    for (const Status& p : decoder->take_problems()) w.problem(p.with_context(name));
    while (auto f = decoder->next_frame()) ULTRON_RETURN_IF_ERROR(w.write(*f));
    return ok_status();
  };
  // Reads wait for bytes or Ctrl-C, whichever comes first.
  auto in = std::make_unique<FdByteSource>(fd, name, false, &stop);
  Seal seal;
  std::vector<uint8_t> buf(1 << 16);
  auto last_growth = std::chrono::steady_clock::now();
  uint64_t bytes_read = 0;  // from the followed file as it is now
  bool fatal = false;
  bool stopped_after_selection = false;  // the rest is unread, not torn
  // Input is read to its end, past a stream's footer: another stream may
  // follow (concatenated files, a live source that restarted). Only a
  // followed file ends at its footer, when no more bytes come.
  while (!stop.requested()) {
    // On a pipe, after a stream's footer, --idle-timeout is how long to wait
    // for another stream; without it the input is read to its end, as cat does.
    if (!o.follow && decoder->ended() && o.idle_timeout > 0) {
      pollfd p{fd, POLLIN, 0};
      const int ready = ::poll(&p, 1, static_cast<int>(std::min(o.idle_timeout * 1000.0, 2e9)));
      if (ready == 0) break;
    }
    // A live encode that restarts truncates its output in place (or the path
    // now names a new file): what follows is a new stream from byte 0. The
    // old stream ends where it was cut (a torn chunk must not wait for bytes
    // of the new one), and the new one is decoded after it, as on a pipe.
    if (o.follow && can_grow) {
      Result<bool> rewritten = follow_rewritten(o, &fd, &bytes_read, &seal, &in);
      if (!rewritten.ok()) {
        w.problem(rewritten.status());
        break;
      }
      if (*rewritten) {
        const Status end = decoder->finish();
        if (Status ws = drain(); !ws.ok()) return report(ws);
        if (!end.ok()) w.problem(end.with_context(name));
        // Cut between chunks, the old stream lacks only its footer: said as
        // for a stream that ends so (QA: exit 0).
        if (!decoder->ended() && w.footer_matters()) w.problem(not_closed(name + " (before it was rewritten)", "written"));
        decoder = std::make_unique<StreamingDecoder>(options);
        last_growth = std::chrono::steady_clock::now();
      }
    }
    auto got = in->read(buf.data(), buf.size());
    if (!got.ok()) {
      if (got.status().code() != ErrorCode::kCancelled) w.problem(got.status());
      break;
    }
    const size_t n = *got;
    if (n == 0) {
      if (!o.follow || !can_grow || decoder->ended()) break;
      if (o.idle_timeout > 0 &&
          std::chrono::duration<double>(std::chrono::steady_clock::now() - last_growth).count() > o.idle_timeout) {
        char waited[32];
        std::snprintf(waited, sizeof waited, "%g", o.idle_timeout);
        w.problem(truncated(o.input + ": no new bytes for " + waited + " s"));
        break;
      }
      std::this_thread::sleep_for(std::chrono::milliseconds(20));
      continue;
    }
    last_growth = std::chrono::steady_clock::now();
    bytes_read += n;
    seal.after(buf.data(), n);
    Status s = decoder->feed(buf.data(), n);
    if (Status ws = drain(); !ws.ok()) return report(ws);
    if (!s.ok()) {
      w.problem(s.with_context(name));
      fatal = true;
      break;
    }
    // A followed file whose selection is all written is done with (QA:
    // --follow --frames 0:2 of a file whose writer had stopped waited for
    // good): the rest of it could only be later frames or a rewrite. A pipe
    // is read to its end, as before: its writer would see the early close as
    // an error, and a later chained stream numbers its segments anew.
    if (o.follow && can_grow && w.selection_complete()) {
      stopped_after_selection = true;
      break;
    }
  }
  if (fd != STDIN_FILENO) ::close(fd);
  Status end = decoder->finish();
  if (Status ws = drain(); !ws.ok()) return report(ws);
  // After a fatal error finish() returns it again: it was reported once
  // already. A torn tail past the selection's end holds no selected frame.
  if (!end.ok() && !stop.requested() && !fatal && !stopped_after_selection) {
    const Status torn = end.with_context(o.input == "-" ? "stdin" : o.input);
    if (!w.selection_complete()) w.problem(torn);
    else if (!o.quiet) std::fprintf(stderr, "ultron decode: past the selected segments: %s\n", printable(torn.message()).c_str());
  }
  if (!stop.requested() && !decoder->ended() && w.footer_matters()) w.problem(not_closed(name, "written"));
  return 0;
}

// http://HOST:PORT/PATH: the bytes come over HTTP (http_ult_source.h, which
// seeks to --from-segment / --segments with index.json or range requests).
int decode_http(const DecodeOptions& o, Writer& w) {
  HttpUltSelection sel;
  sel.first_segment = std::max(o.from_segment, w.selection.segments.first);
  sel.last_segment = w.selection.segments.last;
  if (o.idle_timeout > 0) sel.timeout_s = o.idle_timeout;
  std::string how;
  auto source = open_http_ult(o.input, sel, &how);
  if (!source.ok()) return report(source.status());
  if (!o.quiet) std::fprintf(stderr, "ultron decode: %s: %s\n", o.input.c_str(), printable(how).c_str());
  DecoderOptions options;
  options.from_segment = sel.first_segment;
  StreamingDecoder decoder(options);
  std::vector<uint8_t> buf(1 << 16);
  const StopSignal& stop = stop_on_signals();
  auto drain = [&]() -> Status {
    for (const Status& p : decoder.take_problems()) w.problem(p.with_context(o.input));
    while (auto f = decoder.next_frame())
      ULTRON_RETURN_IF_ERROR(w.write(*f));
    return ok_status();
  };
  bool fatal = false;
  while (!stop.requested()) {
    Result<size_t> n = (*source)->read(buf.data(), buf.size());
    if (!n.ok() || *n == 0) {
      // A connection that failed mid-chunk is the one reason: the decoder's
      // "ends inside a chunk" would be a second line for it (QA).
      if (!n.ok()) w.problem(n.status()), fatal = true;
      break;
    }
    decoder.set_source_offset((*source)->last_read_offset());
    const Status fed = decoder.feed(buf.data(), *n);
    if (Status ws = drain(); !ws.ok()) return report(ws);
    if (!fed.ok()) {
      w.problem(fed.with_context(o.input));
      fatal = true;
      break;
    }
  }
  const Status end = decoder.finish();
  if (Status ws = drain(); !ws.ok()) return report(ws);
  if (!end.ok() && !stop.requested() && !fatal) w.problem(end.with_context(o.input));
  // Range requests leave out the index and footer, on purpose.
  if (!stop.requested() && !decoder.ended() && (*source)->ends_with_footer() && w.footer_matters())
    w.problem(not_closed(o.input, "written"));
  return 0;
}

int run_decode(const DecodeOptions& o) {
  // Else taken for a file name, and "no such file" would mislead.
  if (o.input.rfind("https://", 0) == 0)
    return report(unsupported(o.input + ": https is not supported; use http:// (or a TLS-terminating proxy)"));
  Selection sel;
  if (!o.segments.empty()) {
    auto r = parse_range(o.segments);
    if (!r.ok()) return report(r.status().with_context("--segments"));
    sel.segments = *r;
  }
  if (!o.frames.empty()) {
    auto r = parse_range(o.frames);
    if (!r.ok()) return report(r.status().with_context("--frames"));
    sel.frames = *r;
  }
  sel.from_segment = o.from_segment;
  FrameSinkOptions sink_options;
  sink_options.ascii = o.ascii;
  auto sink = open_frame_sink(o.output, sink_options);
  if (!sink.ok()) return report(sink.status());
  Writer w(**sink, sel, o.quiet);
  const bool streaming = o.input == "-" || o.follow;
  const int code = is_http_url(o.input) ? decode_http(o, w) : streaming ? decode_stream(o, w) : decode_file(o, w);
  if (code != 0) return code;
  if (w.first_problem.ok() && w.written == 0 && !stopped_by_signal()) {
    // A selection past the end is a mistake to say, not an empty success,
    // and the one line said (QA: "wrote 0 frames" came first).
    std::string what;
    if (!o.segments.empty()) what += " --segments " + o.segments;
    if (!o.frames.empty()) what += " --frames " + o.frames;
    if (o.from_segment > 0) what += " --from-segment " + std::to_string(o.from_segment);
    if (!what.empty()) return report_error(what.substr(1) + ": no frame of " + o.input + " is selected");
  }
  if (o.output != "-" && !o.quiet) std::fprintf(stderr, "ultron decode: wrote %llu frames to %s\n", (unsigned long long)w.written, o.output.c_str());
  if (!w.first_problem.ok()) return kExitFailure;  // already printed
  return 0;
}

}  // namespace

void register_decode(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<DecodeOptions>();
  CLI::App* c = root.add_subcommand("decode", "Decode a .ult into frames");
  c->add_option("-i,--input", o->input, "A .ult file, - for a stream on stdin, or http://HOST:PORT/PATH")
      ->required()
      ->check(a_path());
  c->add_option("-o,--output", o->output, "Directory (frame_%05d.ply), pattern (.ply/.obj), or - for a PLY stream")
      ->required()
      ->check(a_path());
  c->add_option("--segments", o->segments, "Only these segments, A:B (0-based, inclusive)")->check(a_range());
  c->add_option("--frames", o->frames, "Only these frames, A:B (0-based, inclusive)")->check(a_range());
  // An unsigned option takes "-1" as 2^64-1: refused here instead.
  c->add_option("--from-segment", o->from_segment, "Start at segment N (skip the earlier ones undecoded)")
      ->transform(integer_in(0, UINT64_MAX));
  c->add_flag("--follow", o->follow, "The file is still being written: decode segments as they are appended, until its footer");
  c->add_option("--idle-timeout", o->idle_timeout,
                "With --follow or over HTTP: give up after this many seconds without new bytes (HTTP default 30); "
                "on stdin: how long to wait for another stream after a footer (default: to the end of input)")
      ->check(number_in(0, 1e6, "seconds"));
  c->add_flag("--ascii", o->ascii, "Write ascii PLY");
  c->add_flag("-q,--quiet", o->quiet, "Errors only on stderr (no progress lines)");
  c->callback([o, &exit_code] { exit_code = run_decode(*o); });
}

}  // namespace ultron::cli
