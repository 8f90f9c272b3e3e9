// Splice responses (format-spec/ult.md, "Splicing"): the prefix, a run of
// consecutive segment chunks copied byte for byte, and a fresh index and
// footer whose offsets are those of the new file. Pure bookkeeping: which
// segments a selection names and where each lands; the bytes are streamed
// by the connection.
#pragma once

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "request_target.h"
#include "ultron/container.h"
#include "ultron/status.h"

namespace ultron::server {

// A selection resolved against the segments a file holds now.
struct SegmentSpan {
  uint64_t first = 0;            // segment number
  std::optional<uint64_t> last;  // nullopt: to the end (live: on as segments come)
};

// `latest` becomes the newest segment (or, in a live file without any yet,
// the first to come). In a closed file both ends must exist; in a live one
// the segments after the newest are still to come. kInvalidArgument (404)
// names what the file holds.
Result<SegmentSpan> resolve_selection(const std::vector<IndexEntry>& segments, const SegmentSelection& selection,
                                      bool live);

// Positions in `segments` of the span's segments that exist now: [first, end).
struct Positions {
  size_t first = 0;
  size_t end = 0;
};
Positions positions_of(const std::vector<IndexEntry>& segments, const SegmentSpan& span);

class SpliceBuilder {
 public:
  explicit SpliceBuilder(uint64_t prefix_size) : size_(prefix_size) {}
  // Records the next segment (its entry in the source file) and returns its
  // entry in the new file. kCorrupt when it does not follow the previous one
  // (a damaged segment left a gap): a splice must not cross it.
  Result<IndexEntry> add(const IndexEntry& source);
  uint64_t size() const { return size_; }  // bytes so far: prefix + segments
  size_t count() const { return entries_.size(); }
  // The index of what was added, and a footer: the last bytes of the splice.
  std::vector<uint8_t> tail() const { return index_and_footer(entries_, size_); }
  uint64_t total_size() const { return size_ + index_and_footer_size(entries_.size()); }

 private:
  uint64_t size_;
  std::vector<IndexEntry> entries_;
};

}  // namespace ultron::server
