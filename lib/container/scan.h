// Internal: the walk over chunks ("Reading without an index" in
// format-spec/ult.md). It is resumable: a growing file is scanned again from
// where the last walk stopped.
#pragma once

#include <optional>
#include <utility>

#include "format.h"
#include "random_access.h"

namespace ultron::ult {

struct ScanState {
  uint64_t pos = 0;  // the next chunk boundary to look at (0: the signature)
  bool have_header = false;
  StreamHeader header;
  uint16_t file_minor = 0;                                   // the file's minor format version
  std::vector<std::pair<uint64_t, uint64_t>> prefix_chunks;  // offset, size: the stream header, then ancillary chunks
  std::vector<std::string> metadata;                         // of the prefix
  bool in_prefix = true;                                     // no segment, index or footer yet
  std::vector<IndexEntry> segments;
  int64_t last_timestamp = 0;  // last frame of the last segment (when payloads are read)
  bool skipped = false;        // bytes were skipped since the last good segment: a gap is explained
  bool last_verified = false;  // the last segment's checksum was checked
  std::vector<ChunkProblem> problems;
  std::optional<ChunkProblem> tail;  // the unusable end (an incomplete chunk: a live file may complete it)
  uint64_t data_end = 0;             // end of the last valid chunk that is not index or footer
  bool expect_footer = false;        // the last chunk was an index
  std::optional<uint64_t> index_offset;
  uint64_t index_end = 0;
  std::vector<IndexEntry> index;
  bool footer_valid = false;  // a footer ends the file and points to an index that lists the chunks
  bool done = false;          // the footer or another stream was met: nothing after belongs to this one
  uint64_t resync_hashed = 0;  // bytes every resynchronisation so far has hashed
};

struct ScanOptions {
  ContainerLimits limits;
  bool verify_all = false;    // read every payload and check every checksum
  bool stop_at_data = false;  // stop before the first segment, index or footer: only the prefix is wanted
};

// Walks from st.pos to the end of the file (or the first incomplete chunk).
// Returns an error only when the file cannot be a .ult for this reader (bad
// signature or stream header, an unknown critical chunk) or reading fails.
Status scan_chunks(const RandomAccess& src, ScanState& st, const ScanOptions& options);

// The first offset >= from where a known chunk with a valid checksum, or a
// signature, lies entirely within the file.
// `hashed`: the bytes earlier resynchronisations of the same file hashed
// (resync_hash_allowance), updated.
Result<std::optional<uint64_t>> resync(const RandomAccess& src, uint64_t from, const ContainerLimits& limits,
                                       uint64_t* hashed);

// What the footer at the end of a file says ("Footer" and "Using the index"
// in format-spec/ult.md). kAbsent: the last bytes are not a footer (a live or
// crashed file). kInvalid: they are, but it or its index cannot be trusted.
struct IndexLookup {
  enum class Kind { kAbsent, kInvalid, kFound } kind = Kind::kAbsent;
  uint64_t problem_offset = 0;
  std::string problem;
  uint64_t index_offset = 0;
  std::vector<IndexEntry> entries;
};
// `data_begin` is where the prefix ends (the first segment, or the index).
// Reads the footer, the index and the headers of the first and last segment.
Result<IndexLookup> lookup_index(const RandomAccess& src, uint64_t data_begin, const ContainerLimits& limits,
                                 uint16_t file_minor);

}  // namespace ultron::ult
