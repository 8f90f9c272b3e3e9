// Demuxer: the push form of the chunk walk ("Reading a live stream" in
// format-spec/ult.md). Every decision waits until the bytes it depends on
// have arrived (or the input has ended), never on how they were split, so
// any chunking of the same bytes gives the same events.
#include <algorithm>
#include <deque>

#include "format.h"

namespace ultron {

using Event = Demuxer::Event;

struct Demuxer::Impl {
  enum class State { kSignature, kStreamHeader, kChunks, kResync, kAfterFooter, kIgnore };

  ContainerLimits limits;
  std::vector<uint8_t> buf;  // unconsumed bytes are buf[head..]
  size_t head = 0;
  uint64_t base = 0;  // stream offset of buf[0]
  uint64_t fed = 0;
  State state = State::kSignature;
  bool any_stream = false;
  bool finished = false;
  bool ended_in_chunk = false;
  Status fatal;
  std::deque<Event> events;

  // The current stream (a byte stream may chain several .ult files).
  uint64_t stream_start = 0;
  uint16_t file_minor = 0;
  std::optional<IndexEntry> last;
  int64_t last_timestamp = 0;
  bool skipped = false;          // a bad range since the last segment explains a gap
  bool had_error = false;        // the index need not list exactly the segments seen
  std::vector<IndexEntry> seen;  // offsets relative to stream_start, like the index
  bool expect_footer = false;
  uint64_t index_at = 0, index_end = 0;  // relative
  std::vector<IndexEntry> index;

  // Resynchronisation after the bad chunk at bad_at.
  uint64_t bad_at = 0, candidate = 0;
  uint64_t resync_hashed = 0;  // bytes every resynchronisation so far has hashed (ult::resync_hash_allowance)
  std::string bad_what;
  bool bad_incomplete = false;

  // (stream offset, source offset) from which the bytes fed are the source's
  // (set_source_offset); messages name source offsets.
  std::vector<std::pair<uint64_t, uint64_t>> origins;

  uint64_t pos() const { return base + head; }
  // Offset `stream_offset` as the source numbers its bytes, for messages.
  uint64_t source_at(uint64_t stream_offset) const {
    auto it = std::upper_bound(origins.begin(), origins.end(), std::make_pair(stream_offset, UINT64_MAX));
    if (it == origins.begin()) return stream_offset;
    --it;
    return it->second + (stream_offset - it->first);
  }
  std::string byte_at(uint64_t stream_offset) const { return std::to_string(source_at(stream_offset)); }
  uint64_t end() const { return base + buf.size(); }
  size_t avail() const { return buf.size() - head; }
  const uint8_t* at(uint64_t offset) const { return buf.data() + (offset - base); }
  void consume_to(uint64_t offset) {
    head = static_cast<size_t>(offset - base);
    // Compact now and then, so feeding a byte at a time stays linear.
    if (head >= 4096 && head >= buf.size() / 2) {
      buf.erase(buf.begin(), buf.begin() + static_cast<ptrdiff_t>(head));
      base += head;
      head = 0;
    }
  }

  void emit(Event::Kind kind, uint64_t offset, Event e = Event{}) {
    e.kind = kind;
    e.offset = offset;
    events.push_back(std::move(e));
  }
  void error(uint64_t offset, Status status) {
    had_error = true;
    Event e;
    e.error = std::move(status);
    emit(Event::Kind::kError, offset, std::move(e));
  }

  void start_stream() {
    stream_start = pos();
    any_stream = true;
    last.reset();
    skipped = had_error = expect_footer = false;
    seen.clear();
    index.clear();
  }

  void begin_resync(uint64_t chunk_at, std::string what, bool incomplete) {
    state = State::kResync;
    bad_at = chunk_at;
    bad_what = std::move(what);
    bad_incomplete = incomplete;
    candidate = chunk_at + 1;
  }

  Status process(bool eof);
  Status signature(bool eof, bool* progress);
  Status stream_header(bool eof, bool* progress);
  Status chunks(bool eof, bool* progress);
  void resync(bool eof, bool* progress);
  void after_footer(bool eof, bool* progress);
  Status on_chunk(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what);
  void on_segment(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what);
  void on_footer(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what);
};

Status Demuxer::Impl::process(bool eof) {
  for (bool progress = true; progress;) {
    progress = false;
    switch (state) {
      case State::kSignature: ULTRON_RETURN_IF_ERROR(signature(eof, &progress)); break;
      case State::kStreamHeader: ULTRON_RETURN_IF_ERROR(stream_header(eof, &progress)); break;
      case State::kChunks: ULTRON_RETURN_IF_ERROR(chunks(eof, &progress)); break;
      case State::kResync: resync(eof, &progress); break;
      case State::kAfterFooter: after_footer(eof, &progress); break;
      case State::kIgnore: consume_to(end()); break;
    }
  }
  return ok_status();
}

Status Demuxer::Impl::signature(bool eof, bool* progress) {
  const size_t n = std::min(avail(), ult::kSignatureSize);
  if (!std::equal(at(pos()), at(pos()) + n, ult::kSignature))
    return corrupt("not a .ult stream (bad signature at byte " + byte_at(pos()) + ")");
  if (n < ult::kSignatureSize) {
    if (eof) return truncated("the stream ends inside the signature at byte " + byte_at(pos()));
    return ok_status();
  }
  start_stream();
  consume_to(pos() + ult::kSignatureSize);
  state = State::kStreamHeader;
  *progress = true;
  return ok_status();
}

Status Demuxer::Impl::stream_header(bool eof, bool* progress) {
  const uint64_t chunk_at = pos();
  const std::string what = "stream header at byte " + byte_at(chunk_at);
  auto wait = [&]() {
    return eof ? truncated(what + ": the stream ends after " + std::to_string(avail()) + " bytes of it") : ok_status();
  };
  if (avail() < ult::kChunkHeaderSize) return wait();
  const ult::ChunkHeader h = ult::parse_chunk_header(at(chunk_at));
  if (h.type != ult::kTypeStreamHeader)
    return corrupt("the first chunk at byte " + byte_at(chunk_at) + " is '" + fourcc_name(h.type) +
                   "', not a stream header (SHDR)");
  if (!ult::plausible_header(h, limits)) return corrupt(what + ": impossible length " + std::to_string(h.length));
  if (avail() < h.total()) return wait();
  if (!ult::checksum_matches(at(chunk_at), h.total())) return corrupt(what + ": checksum mismatch");
  Event e;
  ULTRON_ASSIGN_OR_RETURN(
      e.header, ult::decode_stream_header(at(chunk_at) + ult::kChunkHeaderSize, h.length, limits, what, &file_minor));
  emit(Event::Kind::kHeader, chunk_at, std::move(e));
  consume_to(chunk_at + h.total());
  state = State::kChunks;
  *progress = true;
  return ok_status();
}

Status Demuxer::Impl::chunks(bool eof, bool* progress) {
  const uint64_t chunk_at = pos();
  const std::string where = "chunk at byte " + byte_at(chunk_at);
  if (avail() < ult::kChunkHeaderSize) {
    if (avail() > 0 && eof) {
      begin_resync(chunk_at, where + ": incomplete chunk header", true);
      *progress = true;
    }
    return ok_status();
  }
  if (ult::is_signature(at(chunk_at))) {
    // Another stream follows (chained files, a restarted writer) where this
    // one has no footer: it was not closed, and frames of its open segment
    // may be missing, as at the end of a lone stream without one (QA: a
    // crashed stream then a good one decoded with exit 0). A damaged chunk
    // reported already says why.
    if (!had_error)
      error(chunk_at, truncated("the stream from byte " + byte_at(stream_start) + " has no footer: it was not closed "
                                "(its writer crashed or stopped, or it was cut between chunks) before another "
                                "stream begins at byte " + byte_at(chunk_at) +
                                "; the frames of its complete segments were decoded"));
    state = State::kSignature;
    *progress = true;
    return ok_status();
  }
  const ult::ChunkHeader h = ult::parse_chunk_header(at(chunk_at));
  const size_t shown = std::min<size_t>(avail() - ult::kChunkHeaderSize, 8);
  const std::string what = ult::chunk_label(h, at(chunk_at) + ult::kChunkHeaderSize, shown, source_at(chunk_at));
  if (!ult::plausible_header(h, limits)) {
    begin_resync(
        chunk_at,
        where + ": bad chunk header (type '" + fourcc_name(h.type) + "', length " + std::to_string(h.length) + ")",
        false);
  } else if (avail() < h.total()) {
    if (!eof) return ok_status();  // wait for the rest of the chunk
    begin_resync(
        chunk_at,
        what + ": incomplete chunk (" + std::to_string(avail()) + " of " + std::to_string(h.total()) + " bytes)", true);
  } else if (!ult::checksum_matches(at(chunk_at), h.total())) {
    begin_resync(chunk_at, what + ": checksum mismatch", false);
  } else {
    ULTRON_RETURN_IF_ERROR(on_chunk(h, chunk_at, what));
    consume_to(chunk_at + h.total());
  }
  *progress = true;
  return ok_status();
}

void Demuxer::Impl::resync(bool eof, bool* progress) {
  // Candidates in order; stop at the first valid one, or at one whose bytes
  // have not all arrived yet (it may still turn out valid).
  enum class Outcome { kFound, kWait, kNone } outcome = Outcome::kNone;
  for (;; ++candidate) {
    if (end() - candidate < ult::kChunkHeaderSize) {
      outcome = eof ? Outcome::kNone : Outcome::kWait;
      break;
    }
    const uint8_t* p = at(candidate);
    if (!ult::resync_candidate(p, limits)) continue;
    if (ult::is_signature(p)) {
      outcome = Outcome::kFound;
      break;
    }
    const ult::ChunkHeader h = ult::parse_chunk_header(p);
    if (h.total() > end() - candidate) {
      if (eof) continue;  // it will never be complete
      outcome = Outcome::kWait;
      break;
    }
    if (resync_hashed + h.total() > ult::resync_hash_allowance(candidate)) continue;
    resync_hashed += h.total();
    if (ult::checksum_matches(p, h.total())) {
      outcome = Outcome::kFound;
      break;
    }
  }
  consume_to(candidate);  // nothing before the candidate can matter any more
  if (outcome == Outcome::kWait) return;
  *progress = true;
  state = State::kChunks;
  if (outcome == Outcome::kFound) {
    skipped = true;
    error(bad_at,
          corrupt(bad_what + ult::skipped_bytes(source_at(bad_at), source_at(candidate - 1))));
    return;
  }
  consume_to(end());
  if (bad_incomplete) {
    ended_in_chunk = true;
  } else {
    error(bad_at, corrupt(bad_what + "; the stream ends at byte " + byte_at(end())));
  }
}

void Demuxer::Impl::after_footer(bool eof, bool* progress) {
  const size_t n = std::min(avail(), ult::kSignatureSize);
  if (n == 0) return;
  const bool matches = std::equal(at(pos()), at(pos()) + n, ult::kSignature);
  if (matches && n < ult::kSignatureSize && !eof) return;
  *progress = true;
  if (matches && n == ult::kSignatureSize) {
    state = State::kSignature;
    return;
  }
  error(pos(), trailing_bytes("bytes after the footer at byte " + byte_at(pos()) +
                              " are not another stream (ignored)"));
  state = State::kIgnore;
}

Status Demuxer::Impl::on_chunk(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what) {
  const uint8_t* payload = at(chunk_at) + ult::kChunkHeaderSize;
  if (expect_footer && h.type != ult::kTypeFooter) {
    error(stream_start + index_at,
          corrupt("index at byte " + byte_at(stream_start + index_at) + " is not followed by the footer"));
    expect_footer = false;
  }
  switch (h.type) {
    case ult::kTypeSegment: on_segment(h, chunk_at, what); break;
    case ult::kTypeMetadata: {
      Event e;
      e.metadata.assign(payload, payload + h.length);
      emit(Event::Kind::kMetadata, chunk_at, std::move(e));
      break;
    }
    case ult::kTypeIndex: {
      Result<std::vector<IndexEntry>> entries = ult::decode_index(payload, h.length, limits, what);
      if (!entries.ok()) {
        error(chunk_at, entries.status());
        break;
      }
      index = *entries;
      index_at = chunk_at - stream_start;
      index_end = index_at + h.total();
      expect_footer = true;
      Event e;
      e.index = std::move(entries).value();
      emit(Event::Kind::kIndex, chunk_at, std::move(e));
      break;
    }
    case ult::kTypeFooter: on_footer(h, chunk_at, what); break;
    case ult::kTypeStreamHeader:
      error(chunk_at, corrupt(what + ": a second stream header without a signature (ignored)"));
      break;
    default:
      if (ult::is_critical(h.type))
        return unsupported(what + ": unknown critical chunk (a later version of the format; it cannot be skipped)");
      break;  // ancillary: skipped
  }
  return ok_status();
}

void Demuxer::Impl::on_segment(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what) {
  Result<SegmentPacket> packet =
      ult::decode_segment(at(chunk_at) + ult::kChunkHeaderSize, h.length, limits, file_minor, what);
  if (!packet.ok()) {
    error(chunk_at, Status(packet.status().code(), packet.status().message() + " (segment skipped)"));
    skipped = true;
    return;
  }
  const SegmentInfo& info = packet->info;
  IndexEntry entry;
  entry.number = info.number;
  // In the source's numbering, like the index (a range fetch leaves gaps).
  entry.offset = source_at(chunk_at) - source_at(stream_start);
  entry.size = h.total();
  entry.first_frame = info.first_frame;
  entry.frame_count = info.frame_count();
  entry.first_timestamp = info.timestamps.front();
  // A segment numbered no higher than the one before it repeats frames
  // already given out (a splice of bytes that overlap): reported and skipped,
  // or its frames would come out twice, numbered backwards (QA; ult.md §12).
  if (last && entry.number <= last->number) {
    error(chunk_at, corrupt(what + ": " + ult::sequence_error(*last, entry) + ": a repeat (segment skipped)"));
    return;
  }
  if (last && !skipped) {
    std::string s = ult::sequence_error(*last, entry);
    if (s.empty() && entry.first_timestamp < last_timestamp)
      s = "segment " + std::to_string(entry.number) + " starts before the last frame of segment " +
          std::to_string(last->number);
    if (!s.empty()) error(chunk_at, corrupt(what + ": " + s));
  }
  last = entry;
  last_timestamp = info.timestamps.back();
  skipped = false;
  seen.push_back(entry);
  Event e;
  e.segment = std::move(packet).value();
  emit(Event::Kind::kSegment, chunk_at, std::move(e));
}

void Demuxer::Impl::on_footer(const ult::ChunkHeader& h, uint64_t chunk_at, const std::string& what) {
  Result<uint64_t> points_to = ult::decode_footer(at(chunk_at) + ult::kChunkHeaderSize, h.length, what);
  const uint64_t rel = chunk_at - stream_start;
  // The index chunk's offset as the file numbers it (bytes may have been left out).
  const uint64_t index_in_source = source_at(stream_start + index_at) - source_at(stream_start);
  if (!points_to.ok()) {
    error(chunk_at, points_to.status());
  } else if (!expect_footer || *points_to != index_in_source || index_end != rel) {
    error(chunk_at, corrupt(what + ": points to byte " + std::to_string(*points_to) +
                            " of the stream, which is not an index chunk just before it"));
  } else {
    // Bytes left out (set_source_offset past a gap) may hold segments the
    // index lists: then it need only agree on those fed.
    const bool gap = index_in_source != index_at;
    const std::string mismatch = ult::index_mismatch(index, seen, !had_error && !gap);
    if (!mismatch.empty()) error(stream_start + index_at, corrupt("index disagrees with the chunks: " + mismatch));
  }
  expect_footer = false;
  emit(Event::Kind::kEnd, chunk_at);
  state = State::kAfterFooter;
}

Demuxer::Demuxer(ContainerLimits limits) : impl_(std::make_unique<Impl>()) { impl_->limits = limits; }
Demuxer::~Demuxer() = default;

Status Demuxer::feed(const uint8_t* data, size_t size) {
  Impl& m = *impl_;
  if (!m.fatal.ok()) return m.fatal;
  if (m.finished) return invalid_argument("Demuxer::feed after finish()");
  m.buf.insert(m.buf.end(), data, data + size);
  m.fed += size;
  m.fatal = m.process(false);
  return m.fatal;
}

Status Demuxer::finish() {
  Impl& m = *impl_;
  if (!m.fatal.ok()) return m.fatal;
  if (m.finished) return ok_status();
  m.finished = true;
  m.fatal = m.process(true);
  if (!m.fatal.ok()) return m.fatal;
  if (!m.any_stream) return truncated("the stream ended before a .ult signature");
  if (m.ended_in_chunk)
    return truncated("the stream ends inside a chunk (from byte " + m.byte_at(m.bad_at) + " to " +
                     m.byte_at(m.fed) + ")");
  return ok_status();
}

std::optional<Event> Demuxer::next() {
  if (impl_->events.empty()) return std::nullopt;
  Event e = std::move(impl_->events.front());
  impl_->events.pop_front();
  return e;
}

uint64_t Demuxer::bytes_fed() const { return impl_->fed; }

void Demuxer::set_source_offset(uint64_t offset) {
  Impl& m = *impl_;
  if (m.source_at(m.fed) == offset) return;  // no gap: nothing to note
  if (!m.origins.empty() && m.origins.back().first == m.fed) m.origins.pop_back();
  m.origins.emplace_back(m.fed, offset);
}

}  // namespace ultron
