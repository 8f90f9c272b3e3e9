// UltReader::open_bytes on arbitrary bytes, with the index (kFast) and by a
// verifying walk (kVerify). Whatever it lists must be readable or fail with a
// clean error; what it reads must be the bytes the file holds; a splice of a
// clean file must reopen as a clean, closed file with the same segments.
#include <algorithm>

#include "fuzz_util.h"
#include "ultron/container.h"

using namespace ultron;

namespace {

void check_reader(const UltReader& r, const uint8_t* data, size_t size, OpenMode mode) {
  FUZZ_CHECK(r.size() == size);
  FUZZ_CHECK(r.data_end() <= size);
  for (const ChunkProblem& p : r.problems()) {
    FUZZ_CHECK(!p.message.empty() && p.message.find('\n') == std::string::npos, p.message);
    FUZZ_CHECK(p.offset <= size, p.message);
  }
  const std::vector<IndexEntry>& segs = r.segments();
  uint64_t frames = 0;
  for (size_t i = 0; i < segs.size(); ++i) {
    const IndexEntry& e = segs[i];
    frames += e.frame_count;
    if (mode == OpenMode::kVerify) {
      // A walk lists only chunks it found, in file order.
      FUZZ_CHECK(e.offset + e.size <= size);
      if (i > 0) FUZZ_CHECK(segs[i - 1].offset + segs[i - 1].size <= e.offset);
    }
    Result<std::vector<uint8_t>> chunk = r.read_segment_chunk(i);
    Result<SegmentPacket> packet = r.read_segment(i);
    if (!chunk.ok()) {
      fuzz::check_error(chunk.status());
      FUZZ_CHECK(!packet.ok());
      FUZZ_CHECK(mode == OpenMode::kFast, "a segment the walk found does not read: " + chunk.status().message());
      continue;
    }
    FUZZ_CHECK(chunk->size() == e.size && e.offset + e.size <= size);
    FUZZ_CHECK(std::equal(chunk->begin(), chunk->end(), data + e.offset), "read_segment_chunk is not the file's bytes");
    if (!packet.ok()) {
      fuzz::check_error(packet.status());
      continue;
    }
    FUZZ_CHECK(packet->info.number == e.number && packet->info.first_frame == e.first_frame);
    FUZZ_CHECK(packet->info.frame_count() == e.frame_count && packet->info.timestamps.front() == e.first_timestamp);
    FUZZ_CHECK(std::is_sorted(packet->info.timestamps.begin(), packet->info.timestamps.end()));
  }
  FUZZ_CHECK(frames == r.total_frames());
  Result<std::vector<uint8_t>> prefix = r.read_prefix();
  if (prefix.ok()) {
    FUZZ_CHECK(prefix->size() <= size && std::equal(prefix->begin(), prefix->begin() + 8, data));
  } else {
    fuzz::check_error(prefix.status());
  }
  (void)r.metadata();
  (void)r.has_footer();
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  std::unique_ptr<UltReader> verified;
  for (OpenMode mode : {OpenMode::kFast, OpenMode::kVerify}) {
    Result<std::unique_ptr<UltReader>> r = UltReader::open_bytes(std::vector<uint8_t>(data, data + size), {}, mode);
    if (!r.ok()) {
      fuzz::check_error(r.status());
      continue;
    }
    check_reader(**r, data, size, mode);
    if (mode == OpenMode::kVerify) verified = std::move(*r);
  }
  if (!verified || verified->segments().empty()) return 0;

  // Splice a run chosen from the input's size (cheap and deterministic).
  const std::vector<IndexEntry>& segs = verified->segments();
  const size_t first = size % segs.size();
  const size_t last = first + (size / 7) % (segs.size() - first);
  Result<std::vector<uint8_t>> spliced = splice_segments(*verified, first, last);
  if (!spliced.ok()) {
    fuzz::check_error(spliced.status());
    FUZZ_CHECK(!verified->problems().empty(), "a clean file did not splice: " + spliced.status().message());
    return 0;
  }
  const bool clean = verified->problems().empty();
  Result<std::unique_ptr<UltReader>> again = UltReader::open_bytes(*spliced, {}, OpenMode::kVerify);
  FUZZ_CHECK(again.ok(), "a splice does not open: " + again.status().message());
  const UltReader& s = **again;
  FUZZ_CHECK(s.segments().size() == last - first + 1);
  if (clean) {
    std::string problems;
    for (const ChunkProblem& p : s.problems()) problems += p.message + "; ";
    FUZZ_CHECK(s.problems().empty(), "the splice of a clean file has problems: " + problems);
    FUZZ_CHECK(s.has_footer());
  }
  for (size_t i = 0; i < s.segments().size(); ++i) {
    Result<std::vector<uint8_t>> a = verified->read_segment_chunk(first + i), b = s.read_segment_chunk(i);
    FUZZ_CHECK(a.ok() && b.ok() && *a == *b, "a spliced segment differs from its source");
    FUZZ_CHECK(s.segments()[i].number == segs[first + i].number);
  }
  return 0;
}
