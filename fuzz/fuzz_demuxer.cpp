// The push demuxer fed in pieces of input-chosen sizes must give exactly the
// events (and the same fatal error or end status) of a one-shot feed.
// Input: byte 0 picks the largest piece, bytes 1-2 seed the piece sizes, the
// rest is the stream.
#include <algorithm>

#include "fuzz_util.h"
#include "ultron/container.h"

using namespace ultron;

namespace {

std::string describe(const Demuxer::Event& e) {
  using Kind = Demuxer::Event::Kind;
  std::string s = "@" + std::to_string(e.offset) + " ";
  switch (e.kind) {
    case Kind::kHeader: {
      const StreamHeader& h = e.header;
      s += "header " + std::to_string(h.timebase_num) + "/" + std::to_string(h.timebase_den) + " " +
           fourcc_name(h.codec_id) + " v" + std::to_string(h.codec_version) + " a" + std::to_string(h.attributes) +
           " c" + std::to_string(fuzz::hash_bytes(h.codec_config.data(), h.codec_config.size()));
      break;
    }
    case Kind::kMetadata: s += "meta " + std::to_string(fuzz::hash_bytes(e.metadata.data(), e.metadata.size())); break;
    case Kind::kSegment: {
      const SegmentInfo& i = e.segment.info;
      s += "segment " + std::to_string(i.number) + " f" + std::to_string(i.first_frame) + " t";
      for (int64_t t : i.timestamps) s += std::to_string(t) + ",";
      s += " p" + std::to_string(fuzz::hash_bytes(e.segment.payload.data(), e.segment.payload.size()));
      break;
    }
    case Kind::kIndex:
      s += "index";
      for (const IndexEntry& x : e.index)
        s += " " + std::to_string(x.number) + ":" + std::to_string(x.offset) + ":" + std::to_string(x.size) + ":" +
             std::to_string(x.first_frame) + ":" + std::to_string(x.frame_count) + ":" +
             std::to_string(x.first_timestamp);
      break;
    case Kind::kEnd: s += "end"; break;
    case Kind::kError:
      fuzz::check_error(e.error);
      s += "error " + std::to_string(static_cast<int>(e.error.code())) + " " + e.error.message();
      break;
  }
  return s;
}

struct Run {
  std::vector<std::string> events;
  Status fed, finished;
};

Run demux(const uint8_t* data, size_t size, size_t max_piece, uint64_t seed) {
  Run run;
  Demuxer d;
  fuzz::Rng rng(seed);
  size_t pos = 0;
  while (pos < size && run.fed.ok()) {
    // max_piece 0: the whole input in one call (the reference run).
    const size_t n = max_piece == 0 ? size - pos : std::min(size - pos, 1 + rng.below(max_piece));
    run.fed = d.feed(data + pos, n);
    pos += n;
    // Events are taken between feeds, as a player does.
    while (auto e = d.next()) run.events.push_back(describe(*e));
  }
  if (run.fed.ok()) FUZZ_CHECK(d.bytes_fed() == size);
  run.finished = d.finish();
  while (auto e = d.next()) run.events.push_back(describe(*e));
  return run;
}

std::string status_text(const Status& s) { return std::to_string(static_cast<int>(s.code())) + " " + s.message(); }

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const size_t kPieces[] = {1, 2, 3, 5, 8, 13, 17, 64, 333, 4096};
  fuzz::Bytes in(data, size);
  const size_t max_piece = kPieces[in.u8() % (sizeof kPieces / sizeof kPieces[0])];
  const uint64_t seed = in.u16();
  const uint8_t* stream = in.data();
  const size_t n = in.left();

  const Run whole = demux(stream, n, 0, 0);
  const Run pieces = demux(stream, n, max_piece, seed);
  if (!whole.fed.ok()) fuzz::check_error(whole.fed);
  if (!whole.finished.ok()) fuzz::check_error(whole.finished);
  FUZZ_CHECK(status_text(whole.fed) == status_text(pieces.fed), status_text(whole.fed) + " vs " + status_text(pieces.fed));
  FUZZ_CHECK(status_text(whole.finished) == status_text(pieces.finished),
             status_text(whole.finished) + " vs " + status_text(pieces.finished));
  for (size_t i = 0; i < std::max(whole.events.size(), pieces.events.size()); ++i) {
    const std::string a = i < whole.events.size() ? whole.events[i] : "(none)";
    const std::string b = i < pieces.events.size() ? pieces.events[i] : "(none)";
    FUZZ_CHECK(a == b, "event " + std::to_string(i) + ": " + a + " vs " + b);
  }
  return 0;
}
