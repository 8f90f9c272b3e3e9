// UltReader: random access through the index, or through a walk over the
// chunks when there is no trustworthy index (live, crashed or damaged file).
#include <algorithm>

#include "scan.h"

namespace ultron {

struct UltReader::Impl {
  std::unique_ptr<ult::RandomAccess> src;
  ContainerLimits limits;
  OpenMode mode = OpenMode::kFast;
  ult::ScanState st;
  bool has_footer = false;
  uint64_t data_end = 0;
  std::vector<ChunkProblem> problems;  // st.problems, then st.tail
  // The last bytes of what was read (the checksum that ends its last whole
  // chunk): a file rewritten in place that has grown past them shows other
  // bytes there, and what was read of it is not this file any more.
  static constexpr size_t kSealSize = 8;
  uint8_t seal[kSealSize] = {};
  uint64_t sealed_to = 0;  // where the seal ends; 0: none
  uint64_t generation = 0;

  void take_seal() {
    sealed_to = st.pos >= kSealSize && st.pos <= src->size() && src->read(st.pos - kSealSize, kSealSize, seal).ok()
                    ? st.pos
                    : 0;
  }

  bool seal_holds() const {
    if (sealed_to == 0) return true;
    uint8_t now[kSealSize];
    return src->read(sealed_to - kSealSize, kSealSize, now).ok() && std::equal(now, now + kSealSize, seal);
  }

  // Everything known may be wrong: read the file again from its start.
  Status start_over() {
    ++generation;
    return load();
  }

  Status load() {
    st = ult::ScanState{};
    has_footer = false;
    sealed_to = 0;  // none until a walk ends; a file closed by its index is not walked again
    if (mode == OpenMode::kFast) {
      ULTRON_RETURN_IF_ERROR(ult::scan_chunks(*src, st, {limits, false, true}));
      if (!st.tail && !st.done) {
        ULTRON_ASSIGN_OR_RETURN(ult::IndexLookup found, ult::lookup_index(*src, st.pos, limits, st.file_minor));
        if (found.kind == ult::IndexLookup::Kind::kFound) {
          st.segments = std::move(found.entries);
          st.done = true;
          has_footer = true;
          data_end = found.index_offset;
          collect();
          return ok_status();
        }
        if (found.kind == ult::IndexLookup::Kind::kInvalid) {
          ULTRON_RETURN_IF_ERROR(scan());
          // The walk usually meets the same bad chunk; say it once, with the walk's words.
          const bool repeated = std::any_of(problems.begin(), problems.end(),
                                            [&](const ChunkProblem& p) { return p.offset == found.problem_offset; });
          if (!repeated)
            st.problems.insert(st.problems.begin(),
                               {found.problem_offset, found.problem + "; the segments were found by scanning"});
          collect();
          return ok_status();
        }
      }
    }
    return scan();
  }

  Status scan() {
    st.tail.reset();
    ULTRON_RETURN_IF_ERROR(ult::scan_chunks(*src, st, {limits, mode == OpenMode::kVerify, false}));
    has_footer = st.footer_valid;
    data_end = st.data_end;
    collect();
    take_seal();
    return ok_status();
  }

  void collect() {
    problems = st.problems;
    if (st.tail) problems.push_back(*st.tail);
  }
};

UltReader::UltReader() : impl_(std::make_unique<Impl>()) {}
UltReader::~UltReader() = default;

Result<std::unique_ptr<UltReader>> UltReader::open_file(const std::string& path, ContainerLimits limits,
                                                        OpenMode mode) {
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<ult::RandomAccess> src, ult::open_file_access(path));
  std::unique_ptr<UltReader> r(new UltReader());
  r->impl_->src = std::move(src);
  r->impl_->limits = limits;
  r->impl_->mode = mode;
  ULTRON_RETURN_IF_ERROR(r->impl_->load());
  return r;
}

Result<std::unique_ptr<UltReader>> UltReader::open_bytes(std::vector<uint8_t> bytes, ContainerLimits limits,
                                                         OpenMode mode) {
  std::unique_ptr<UltReader> r(new UltReader());
  r->impl_->src = ult::memory_access(std::move(bytes));
  r->impl_->limits = limits;
  r->impl_->mode = mode;
  ULTRON_RETURN_IF_ERROR(r->impl_->load());
  return r;
}

const StreamHeader& UltReader::header() const { return impl_->st.header; }
const std::vector<IndexEntry>& UltReader::segments() const { return impl_->st.segments; }
std::vector<std::string> UltReader::metadata() const { return impl_->st.metadata; }
bool UltReader::has_footer() const { return impl_->has_footer; }
const std::vector<ChunkProblem>& UltReader::problems() const { return impl_->problems; }
std::optional<uint64_t> UltReader::another_stream_at() const {
  for (const ChunkProblem& p : impl_->problems)
    if (p.another_stream) return p.offset;
  return std::nullopt;
}
uint64_t UltReader::size() const { return impl_->src->size(); }
uint64_t UltReader::data_end() const { return impl_->data_end; }
uint16_t UltReader::format_minor_version() const { return impl_->st.file_minor; }
uint64_t UltReader::generation() const { return impl_->generation; }

uint64_t UltReader::total_frames() const {
  uint64_t n = 0;
  for (const IndexEntry& e : impl_->st.segments) n += e.frame_count;
  return n;
}

Result<std::vector<uint8_t>> UltReader::read_segment_chunk(size_t i) const {
  const std::vector<IndexEntry>& segments = impl_->st.segments;
  if (i >= segments.size())
    return invalid_argument("segment position " + std::to_string(i) + " is out of range (" +
                            std::to_string(segments.size()) + " segments)");
  const IndexEntry& e = segments[i];
  const std::string what = "segment " + std::to_string(e.number) + " at byte " + std::to_string(e.offset);
  const ult::RandomAccess& src = *impl_->src;
  if (e.offset > src.size() || e.size > src.size() - e.offset)
    return truncated(what + ": the file ends at byte " + std::to_string(src.size()));
  ULTRON_ASSIGN_OR_RETURN(std::vector<uint8_t> chunk, src.read_bytes(e.offset, e.size));
  const ult::ChunkHeader h = ult::parse_chunk_header(chunk.data());
  if (h.type != ult::kTypeSegment || h.total() != e.size)
    return corrupt(what + ": the chunk there is '" + fourcc_name(h.type) + "' of " + std::to_string(h.total()) +
                   " bytes, the index says a segment of " + std::to_string(e.size));
  if (!ult::checksum_matches(chunk.data(), chunk.size())) return corrupt(what + ": checksum mismatch");
  ULTRON_ASSIGN_OR_RETURN(const ult::SegmentFixed fixed,
                          ult::decode_segment_fixed(chunk.data() + ult::kChunkHeaderSize, h.length, impl_->limits,
                                                    impl_->st.file_minor, what));
  if (!(ult::entry_for(fixed, e.offset, e.size) == e))
    return corrupt(what + ": the chunk holds segment " + std::to_string(fixed.number) + " with " +
                   std::to_string(fixed.frame_count) + " frames from frame " + std::to_string(fixed.first_frame) +
                   ", the index disagrees");
  return chunk;
}

Result<SegmentPacket> UltReader::read_segment(size_t i) const {
  ULTRON_ASSIGN_OR_RETURN(std::vector<uint8_t> chunk, read_segment_chunk(i));
  const IndexEntry& e = impl_->st.segments[i];
  return ult::decode_segment_chunk(std::move(chunk), impl_->limits, impl_->st.file_minor,
                                   "segment " + std::to_string(e.number) + " at byte " + std::to_string(e.offset));
}

Result<std::vector<uint8_t>> UltReader::read_prefix() const {
  std::vector<uint8_t> out(ult::kSignature, ult::kSignature + ult::kSignatureSize);
  for (const auto& [offset, size] : impl_->st.prefix_chunks) {
    const size_t at = out.size();
    out.resize(at + size);
    ULTRON_RETURN_IF_ERROR(impl_->src->read(offset, size, out.data() + at));
  }
  return out;
}

Status UltReader::refresh() {
  Impl& m = *impl_;
  const uint64_t before = m.src->size();
  ULTRON_RETURN_IF_ERROR(m.src->refresh());
  if (m.src->size() == before) return ok_status();
  // Shrunk, grown after its footer (reopened by a writer) or rewritten in
  // place: what we knew may be wrong, start over.
  if (m.src->size() < before || m.st.done || !m.seal_holds()) return m.start_over();
  return m.scan();
}

}  // namespace ultron
