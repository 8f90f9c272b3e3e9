// The chunk walk ("Reading without an index" in format-spec/ult.md). Segment
// payloads are skipped unless asked for; a segment chunk is verified anyway
// when anything about it looks wrong (its header, its place in the sequence,
// or what follows it), so a flipped length or number is caught here and not
// only when the segment is read.
#include "scan.h"

#include <algorithm>

namespace ultron::ult {
namespace {

class Scanner {
 public:
  Scanner(const RandomAccess& src, ScanState& st, const ScanOptions& opt)
      : src_(src), st_(st), opt_(opt), first_new_(st.segments.size()) {}

  Status run() {
    ULTRON_RETURN_IF_ERROR(start());
    while (!st_.done && st_.pos < src_.size()) {
      ULTRON_ASSIGN_OR_RETURN(const bool more, step());
      if (!more) break;
    }
    return ok_status();
  }

 private:
  uint64_t size() const { return src_.size(); }
  static std::string at_byte(uint64_t at) { return " at byte " + std::to_string(at); }
  void problem(uint64_t at, std::string message) { st_.problems.push_back(ChunkProblem{at, std::move(message)}); }

  // The signature and the stream header: without them nothing else means anything.
  Status start() {
    if (st_.pos == 0) {
      if (size() < kSignatureSize)
        return truncated("the file has " + std::to_string(size()) + " bytes, fewer than the 8-byte .ult signature");
      uint8_t sig[kSignatureSize];
      ULTRON_RETURN_IF_ERROR(src_.read(0, kSignatureSize, sig));
      if (!is_signature(sig)) {
        const bool damaged = std::equal(sig, sig + 4, kSignature);
        return corrupt(damaged ? "the .ult signature at byte 0 is damaged (a text-mode transfer?)"
                               : "not a .ult file (bad signature at byte 0)");
      }
      st_.pos = kSignatureSize;
    }
    if (st_.have_header) return ok_status();
    const uint64_t at = st_.pos;
    const std::string what = "stream header" + at_byte(at);
    if (size() - at < kChunkHeaderSize)
      return truncated(what + ": incomplete (the file ends at byte " + std::to_string(size()) + ")");
    uint8_t raw[kChunkHeaderSize];
    ULTRON_RETURN_IF_ERROR(src_.read(at, kChunkHeaderSize, raw));
    const ChunkHeader h = parse_chunk_header(raw);
    if (h.type != kTypeStreamHeader)
      return corrupt("the first chunk" + at_byte(at) + " is '" + fourcc_name(h.type) + "', not a stream header (SHDR)");
    if (!plausible_header(h, opt_.limits)) return corrupt(what + ": impossible length " + std::to_string(h.length));
    if (h.total() > size() - at)
      return truncated(what + ": incomplete (" + std::to_string(size() - at) + " of " + std::to_string(h.total()) +
                       " bytes)");
    ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> chunk, src_.read_bytes(at, h.total()));
    if (!checksum_matches(chunk.data(), chunk.size())) return corrupt(what + ": checksum mismatch");
    ULTRON_ASSIGN_OR_RETURN(st_.header, decode_stream_header(chunk.data() + kChunkHeaderSize, h.length, opt_.limits,
                                                             what, &st_.file_minor));
    st_.have_header = true;
    st_.prefix_chunks.emplace_back(at, h.total());
    st_.pos = st_.data_end = at + h.total();
    return ok_status();
  }

  // A chunk boundary is expected here: is one?
  bool looks_like_boundary(uint64_t at) {
    if (at == size()) return true;
    if (size() - at < kChunkHeaderSize) return false;
    if (!read_head(at, &ahead_).ok()) return false;
    return is_signature(ahead_.data()) || plausible_header(parse_chunk_header(ahead_.data()), opt_.limits);
  }

  // The first bytes of the chunk at `at` (its header and a segment's fixed
  // fields). The look past a segment reads what the next step needs, so a
  // walk costs one read per chunk, not two.
  Status read_head(uint64_t at, std::vector<uint8_t>* out) {
    const size_t n = static_cast<size_t>(std::min<uint64_t>(size() - at, kChunkHeaderSize + kSegmentFixedSize));
    if (out != &ahead_ && ahead_at_ == at && ahead_.size() == n) {
      *out = ahead_;
      return ok_status();
    }
    out->resize(n);
    ULTRON_RETURN_IF_ERROR(src_.read(at, n, out->data()));
    if (out == &ahead_) ahead_at_ = at;
    return ok_status();
  }

  // The chunk at `at` is unusable: carry on at the next valid chunk, or stop
  // with an unusable tail (which a growing file may still complete).
  Result<bool> skip_bad(uint64_t at, const std::string& what, const std::string& reason) {
    ULTRON_ASSIGN_OR_RETURN(const std::optional<uint64_t> next, resync(src_, at + 1, opt_.limits, &st_.resync_hashed));
    if (next) {
      problem(at, what + ": " + reason + skipped_bytes(at, *next - 1));
      st_.pos = *next;
      st_.skipped = true;
      return true;
    }
    st_.tail = ChunkProblem{at, what + ": " + reason + "; the file ends at byte " + std::to_string(size()), true};
    return false;
  }

  Result<bool> step() {
    const uint64_t at = st_.pos;
    const uint64_t avail = size() - at;
    if (avail < kChunkHeaderSize)
      return skip_bad(at, "chunk" + at_byte(at), "incomplete chunk header (" + std::to_string(avail) + " bytes)");
    std::vector<uint8_t> chunk;
    ULTRON_RETURN_IF_ERROR(read_head(at, &chunk));
    if (is_signature(chunk.data())) {
      // The end of this stream, not damage in it (ChunkProblem::tail).
      st_.problems.push_back(
          ChunkProblem{at, "another stream begins" + at_byte(at) +
                               " (concatenated files) where the first has no footer (not closed by its writer): only "
                               "the first is read",
                           true, true});
      st_.done = true;
      return false;
    }
    const ChunkHeader h = parse_chunk_header(chunk.data());
    const std::string what = chunk_label(h, chunk.data() + kChunkHeaderSize, chunk.size() - kChunkHeaderSize, at);
    if (!plausible_header(h, opt_.limits))
      return skip_bad(at, "chunk" + at_byte(at),
                      "bad chunk header (type '" + fourcc_name(h.type) + "', length " + std::to_string(h.length) + ")");
    if (h.total() > avail)
      return skip_bad(at, what,
                      "incomplete chunk (" + std::to_string(avail) + " of " + std::to_string(h.total()) + " bytes)");
    if (chunk.size() > h.total()) chunk.resize(h.total());  // a small chunk: keep only its own bytes
    const bool segment = h.type == kTypeSegment;
    if (opt_.stop_at_data && (segment || h.type == kTypeIndex || h.type == kTypeFooter)) return false;

    bool verified = false;
    auto verify = [&]() -> Result<bool> {
      if (chunk.size() < h.total()) {
        ULTRON_ASSIGN_OR_RETURN(chunk, src_.read_bytes(at, h.total()));
      }
      verified = true;
      return checksum_matches(chunk.data(), chunk.size());
    };
    if (!segment || opt_.verify_all) {
      ULTRON_ASSIGN_OR_RETURN(const bool good, verify());
      if (!good) return skip_bad(at, what, "checksum mismatch");
    }
    if (segment) return on_segment(at, h, what, chunk, verified, verify);
    if (st_.expect_footer && h.type != kTypeFooter) {
      problem(*st_.index_offset, "index" + at_byte(*st_.index_offset) + " is not followed by the footer");
      st_.expect_footer = false;
    }
    const uint64_t end = at + h.total();
    switch (h.type) {
      case kTypeIndex: on_index(at, h, what, chunk); break;
      case kTypeFooter: on_footer(at, h, what, chunk); break;
      case kTypeStreamHeader: problem(at, what + ": a second stream header inside the stream (ignored)"); break;
      case kTypeMetadata:
        if (st_.in_prefix) st_.metadata.emplace_back(chunk.begin() + kChunkHeaderSize, chunk.end() - kChecksumSize);
        break;
      default:
        if (is_critical(h.type))
          return unsupported(what + ": unknown critical chunk (a later version of the format; it cannot be skipped)");
        break;  // ancillary: skipped
    }
    if (h.type != kTypeIndex && h.type != kTypeFooter) {
      if (st_.in_prefix && h.type != kTypeStreamHeader) st_.prefix_chunks.emplace_back(at, h.total());
      st_.data_end = end;
    }
    st_.pos = end;
    return !st_.done;
  }

  template <typename Verify>
  Result<bool> on_segment(uint64_t at, const ChunkHeader& h, const std::string& what, std::vector<uint8_t>& chunk,
                          bool verified, Verify& verify) {
    const uint64_t end = at + h.total();
    Result<SegmentFixed> fixed =
        decode_segment_fixed(chunk.data() + kChunkHeaderSize, h.length, opt_.limits, st_.file_minor, what);
    std::string sequence;
    if (fixed.ok() && !st_.segments.empty())
      sequence = sequence_error(st_.segments.back(), entry_for(*fixed, at, h.total()));
    if (!verified && (!fixed.ok() || !sequence.empty() || !looks_like_boundary(end))) {
      ULTRON_ASSIGN_OR_RETURN(const bool good, verify());
      if (!good) return skip_bad(at, what, "checksum mismatch");
    }
    if (st_.expect_footer) {
      problem(*st_.index_offset, "index" + at_byte(*st_.index_offset) + " is not followed by the footer");
      st_.expect_footer = false;
    }
    st_.in_prefix = false;
    st_.pos = end;
    // A valid checksum over a bad header: the writer was wrong, the chunk is unusable.
    if (!fixed.ok()) return skip_segment(at, fixed.status().message());
    if (opt_.verify_all) {
      SegmentInfo info;
      Result<size_t> parsed =
          decode_segment_info(chunk.data() + kChunkHeaderSize, h.length, opt_.limits, st_.file_minor, what, &info);
      if (!parsed.ok()) return skip_segment(at, parsed.status().message());
      const std::vector<int64_t>& t = info.timestamps;
      if (!st_.segments.empty() && t.front() < st_.last_timestamp)
        problem(at, what + ": starts at time " + std::to_string(t.front()) +
                        ", before the last frame of the previous segment (" + std::to_string(st_.last_timestamp) + ")");
      st_.last_timestamp = t.back();
    }
    const bool sequence_broken = !sequence.empty() && !st_.skipped;
    bool previous_damaged = false;
    if (sequence_broken) {
      ULTRON_ASSIGN_OR_RETURN(previous_damaged, drop_damaged_previous());
    }
    // A segment numbered no higher than the one before it repeats frames
    // already listed (bytes that overlap): reported and skipped (ult.md §12).
    // Not a bad range: the next segment's sequence is still checked against
    // the one before the repeat (review: a gap after a repeat went unsaid).
    if (!st_.segments.empty() && fixed->number <= st_.segments.back().number) {
      st_.data_end = end;
      problem(at, what + ": " + sequence_error(st_.segments.back(), entry_for(*fixed, at, h.total())) +
                      ": a repeat (segment skipped)");
      return true;
    }
    if (sequence_broken && !previous_damaged) problem(at, what + ": " + sequence);
    st_.segments.push_back(entry_for(*fixed, at, h.total()));
    st_.last_verified = verified;
    st_.skipped = false;
    st_.data_end = end;
    return true;
  }

  // A good segment out of sequence after one whose checksum was not checked:
  // the damage may be the earlier one's (a flipped frame count or first
  // frame), which is then dropped with the damage named, rather than the
  // good one blamed. Only a segment of this walk: one that an earlier walk of
  // a growing file found stays, as readers may have used its position.
  Result<bool> drop_damaged_previous() {
    if (st_.last_verified || st_.segments.size() <= first_new_) return false;
    const IndexEntry previous = st_.segments.back();
    ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> chunk, src_.read_bytes(previous.offset, previous.size));
    if (checksum_matches(chunk.data(), chunk.size())) return false;
    const std::string what = chunk_label(parse_chunk_header(chunk.data()), chunk.data() + kChunkHeaderSize,
                                         chunk.size() - kChunkHeaderSize, previous.offset);
    problem(previous.offset,
            what + ": checksum mismatch" + skipped_bytes(previous.offset, previous.offset + previous.size - 1));
    st_.segments.pop_back();
    return true;
  }

  bool skip_segment(uint64_t at, const std::string& message) {
    problem(at, message + " (segment skipped)");
    st_.skipped = true;
    return true;
  }

  void on_index(uint64_t at, const ChunkHeader& h, const std::string& what, const std::vector<uint8_t>& chunk) {
    st_.in_prefix = false;
    if (st_.index_offset) problem(at, what + ": a second index");
    Result<std::vector<IndexEntry>> entries =
        decode_index(chunk.data() + kChunkHeaderSize, h.length, opt_.limits, what);
    if (!entries.ok()) {
      problem(at, entries.status().message());
      st_.index_offset.reset();
      return;
    }
    st_.index = std::move(entries).value();
    st_.index_offset = at;
    st_.index_end = at + h.total();
    st_.expect_footer = true;
  }

  void on_footer(uint64_t at, const ChunkHeader& h, const std::string& what, const std::vector<uint8_t>& chunk) {
    st_.in_prefix = false;
    st_.done = true;
    const uint64_t end = at + h.total();
    bool valid = false;
    Result<uint64_t> index_at = decode_footer(chunk.data() + kChunkHeaderSize, h.length, what);
    if (!index_at.ok()) {
      problem(at, index_at.status().message());
    } else if (!st_.expect_footer || *st_.index_offset != *index_at || st_.index_end != at) {
      problem(at,
              what + ": points to byte " + std::to_string(*index_at) + ", which is not an index chunk just before it");
    } else {
      const std::string mismatch = index_mismatch(st_.index, st_.segments, st_.problems.empty());
      if (!mismatch.empty())
        problem(*index_at, "index" + at_byte(*index_at) + " disagrees with the chunks: " + mismatch);
      valid = mismatch.empty();
    }
    st_.expect_footer = false;
    st_.footer_valid = valid && end == size();
    if (end == size()) return;
    uint8_t next[kSignatureSize] = {};
    if (size() - end >= kSignatureSize && src_.read(end, kSignatureSize, next).ok() && is_signature(next))
      st_.problems.push_back(ChunkProblem{
          end, "another stream begins" + at_byte(end) + " (concatenated files): only the first is read", false, true});
    else
      problem(end, std::to_string(size() - end) + " trailing byte(s) after the footer" + at_byte(at));
  }

  const RandomAccess& src_;
  ScanState& st_;
  const ScanOptions& opt_;
  const size_t first_new_;  // segments before it were found by an earlier walk
  std::vector<uint8_t> ahead_;
  uint64_t ahead_at_ = ~uint64_t{0};
};

}  // namespace

Status scan_chunks(const RandomAccess& src, ScanState& st, const ScanOptions& options) {
  return Scanner(src, st, options).run();
}

}  // namespace ultron::ult
