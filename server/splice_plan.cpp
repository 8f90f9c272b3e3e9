#include "splice_plan.h"

namespace ultron::server {
namespace {

std::string holds(const std::vector<IndexEntry>& s) {
  if (s.empty()) return "the file has no segment";
  return "the file has segments " + std::to_string(s.front().number) + ":" + std::to_string(s.back().number);
}

}  // namespace

Result<SegmentSpan> resolve_selection(const std::vector<IndexEntry>& segments, const SegmentSelection& selection,
                                      bool live) {
  SegmentSpan span;
  span.last = selection.last;
  if (selection.latest) {
    if (segments.empty() && !live) return invalid_argument("no segment: the file has none");
    span.first = segments.empty() ? 0 : segments.back().number;
    return span;
  }
  span.first = selection.first;
  const bool before = !segments.empty() && span.first < segments.front().number;
  const bool after_first = segments.empty() || span.first > segments.back().number;
  const bool after_last = span.last && (segments.empty() || *span.last > segments.back().number);
  if (before || (!live && (after_first || after_last))) {
    const uint64_t missing = before || after_first ? span.first : *span.last;
    return invalid_argument("no segment " + std::to_string(missing) + " (" + holds(segments) + ")");
  }
  return span;
}

Positions positions_of(const std::vector<IndexEntry>& segments, const SegmentSpan& span) {
  Positions p;
  while (p.first < segments.size() && segments[p.first].number < span.first) ++p.first;
  p.end = p.first;
  while (p.end < segments.size() && (!span.last || segments[p.end].number <= *span.last)) ++p.end;
  return p;
}

Result<IndexEntry> SpliceBuilder::add(const IndexEntry& source) {
  if (!entries_.empty()) {
    const IndexEntry& prev = entries_.back();
    if (source.number != prev.number + 1 || source.first_frame != prev.first_frame + prev.frame_count)
      return corrupt("segment " + std::to_string(source.number) + " does not follow segment " +
                     std::to_string(prev.number) + ": a splice cannot cross the gap");
  }
  IndexEntry e = source;
  e.offset = size_;
  size_ += e.size;
  entries_.push_back(e);
  return e;
}

}  // namespace ultron::server
