// The .ult container (normative text: format-spec/ult.md). A file is an
// 8-byte signature, then chunks `length | type | payload | checksum`:
// a stream header, optional metadata, segment packets (opaque codec payloads
// with the frame numbers and times the container needs for seeking), and at
// close an index and a fixed-size footer. The writer only appends; any
// stream header + run of consecutive segments is itself a valid file.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ultron/status.h"

namespace ultron {

// A four-character code as stored in the file: the first character in the low byte.
constexpr uint32_t make_fourcc(char a, char b, char c, char d) {
  return static_cast<uint32_t>(static_cast<uint8_t>(a)) | static_cast<uint32_t>(static_cast<uint8_t>(b)) << 8 |
         static_cast<uint32_t>(static_cast<uint8_t>(c)) << 16 | static_cast<uint32_t>(static_cast<uint8_t>(d)) << 24;
}
// "SEGM" for printable codes, else "0x4d474553" (for messages and `ultron info`).
std::string fourcc_name(uint32_t code);

// What the whole stream shares. The container reads the time base; the codec
// owns `codec_config` (quantization, attribute coding) and never sees bytes
// the container needs.
struct StreamHeader {
  uint32_t timebase_num = 1;        // a tick lasts timebase_num / timebase_den seconds
  uint32_t timebase_den = 1000000;  // default: microseconds
  uint32_t codec_id = 0;            // four-character code of the segment codec
  uint16_t codec_version = 0;
  uint32_t attributes = 0;          // kAttribute* bits: what the frames carry
  std::vector<uint8_t> codec_config;
};

enum : uint32_t {
  kAttributeNormals = 1u << 0,
  kAttributeUvs = 1u << 1,
  kAttributeColors = 1u << 2,  // colour_channels in the codec config
  // Bits 3-31 are reserved (zero) in format version 1.
  kAttributesKnown = kAttributeNormals | kAttributeUvs | kAttributeColors,
};

// The container's view of a segment: enough to index and seek it.
struct SegmentInfo {
  uint64_t number = 0;               // 0, 1, 2, ... in the original stream
  uint64_t first_frame = 0;          // index of its first frame in the original stream
  std::vector<int64_t> timestamps;   // ticks, one per frame, non-decreasing
  uint32_t frame_count() const { return static_cast<uint32_t>(timestamps.size()); }
};

bool operator==(const StreamHeader& a, const StreamHeader& b);
bool operator==(const SegmentInfo& a, const SegmentInfo& b);

struct SegmentPacket {
  SegmentInfo info;
  std::vector<uint8_t> payload;  // the codec's bytes
};

// One row of the index (and of `ultron info`).
struct IndexEntry {
  uint64_t number = 0;
  uint64_t offset = 0;       // byte offset of the segment chunk in the file
  uint64_t size = 0;         // bytes of the whole chunk (header, payload, checksum)
  uint64_t first_frame = 0;
  uint32_t frame_count = 0;
  int64_t first_timestamp = 0;
};
bool operator==(const IndexEntry& a, const IndexEntry& b);

// Limits every reader enforces before allocating (format-spec/ult.md, "Limits").
struct ContainerLimits {
  uint32_t max_chunk_payload = 1u << 30;  // 1 GiB
  uint32_t max_frames_per_segment = 1u << 20;
  uint64_t max_segments = 1ull << 32;
  uint32_t max_metadata = 1u << 24;
  uint32_t max_codec_config = 1u << 24;
};

// Where the writer's bytes go. Each write is complete when it returns; flush
// pushes them to the operating system (a pipe reader or a tailing server sees
// them).
class ByteSink {
 public:
  virtual ~ByteSink() = default;
  virtual Status write(const uint8_t* data, size_t size) = 0;
  virtual Status flush() = 0;
};

// Writes to a file descriptor (a file, stdout, a socket); owns it if asked.
class FdByteSink : public ByteSink {
 public:
  FdByteSink(int fd, std::string name, bool owns = false) : fd_(fd), name_(std::move(name)), owns_(owns) {}
  ~FdByteSink() override;
  FdByteSink(const FdByteSink&) = delete;
  FdByteSink& operator=(const FdByteSink&) = delete;
  Status write(const uint8_t* data, size_t size) override;
  Status flush() override;

 private:
  int fd_;
  std::string name_;
  bool owns_;
};
// Creates (truncates) a file for writing.
Result<std::unique_ptr<FdByteSink>> create_file_sink(const std::string& path);

class MemoryByteSink : public ByteSink {
 public:
  Status write(const uint8_t* data, size_t size) override {
    bytes.insert(bytes.end(), data, data + size);
    return ok_status();
  }
  Status flush() override { return ok_status(); }
  std::vector<uint8_t> bytes;
};

class UltWriter {
 public:
  // Writes the signature and the stream header, and flushes them.
  static Result<std::unique_ptr<UltWriter>> create(ByteSink& sink, const StreamHeader& header);

  // A metadata chunk (UTF-8 JSON that readers may ignore).
  Status write_metadata(const std::string& json);
  // Appends a segment and flushes it, so it is readable as soon as this returns.
  // Numbers must follow each other (0, 1, 2, ...) and frames must follow on.
  Status write_segment(const SegmentPacket& packet);
  // Appends the index and the footer. Nothing can be written after. A writer
  // destroyed without close() leaves a file without them, like a crash:
  // readers scan it and `ultron verify --repair` completes it.
  Status close();

  uint64_t bytes_written() const;
  const std::vector<IndexEntry>& index() const;
  ~UltWriter();

 private:
  UltWriter();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// What a reader found wrong with one chunk, while it kept going.
struct ChunkProblem {
  uint64_t offset = 0;
  std::string message;  // names its chunk and byte ("index at byte 620: ..."): printed as it is
  // Where the stream's usable bytes end, nothing damaged before it: an
  // incomplete chunk with no valid one after it (torn by a crash, or still
  // being written), or another stream that begins there.
  bool tail = false;
  // Another stream begins here (concatenated files, a restarted live
  // source): the rest of the file is data, not a torn tail to cut.
  bool another_stream = false;
};

// kFast: use the index when the footer is valid (reads the header, the footer
// and the index, not the payloads), else walk chunk headers. kVerify: walk
// every chunk and check every checksum, and compare the index with the chunks
// (what `ultron verify` reports).
enum class OpenMode { kFast, kVerify };

// Random access to a complete or growing file (or a byte buffer).
class UltReader {
 public:
  // Uses the index when the footer is valid, else rebuilds it by walking
  // chunk headers, stopping cleanly at the first incomplete chunk. Fails only
  // when the file cannot be read as a .ult at all (signature, stream header,
  // an unknown critical chunk); everything else is a problem().
  static Result<std::unique_ptr<UltReader>> open_file(const std::string& path, ContainerLimits limits = {},
                                                      OpenMode mode = OpenMode::kFast);
  static Result<std::unique_ptr<UltReader>> open_bytes(std::vector<uint8_t> bytes, ContainerLimits limits = {},
                                                       OpenMode mode = OpenMode::kFast);
  ~UltReader();

  const StreamHeader& header() const;
  // With a trusted index (kFast), its entries: a damaged segment shows up
  // when it is read. Otherwise the valid segment chunks the walk found.
  const std::vector<IndexEntry>& segments() const;
  // The metadata chunks before the first segment (those every splice keeps).
  std::vector<std::string> metadata() const;
  bool has_footer() const;          // false: live, crashed or cut without one
  uint64_t total_frames() const;
  uint64_t size() const;            // bytes of the file when last opened or refreshed
  // End of the last complete, valid chunk that is neither index nor footer:
  // where `verify --repair` appends the index.
  uint64_t data_end() const;
  uint16_t format_minor_version() const;  // of format version 1 (the major is always 1)
  // Problems met while opening (a bad chunk skipped during a scan, an index
  // that disagrees with the chunks), then the unusable tail if any (an
  // incomplete last chunk: torn by a crash, or still being written).
  const std::vector<ChunkProblem>& problems() const;
  // Where another stream begins in the file (concatenated files, a restarted
  // live source), if one does: the problem whose another_stream is set.
  std::optional<uint64_t> another_stream_at() const;

  // Reads and verifies segment `i` (position in segments()).
  Result<SegmentPacket> read_segment(size_t i) const;
  // The raw bytes of segment chunk `i`, verified: what a splice copies.
  Result<std::vector<uint8_t>> read_segment_chunk(size_t i) const;
  // The raw bytes of the signature + stream header chunk (+ metadata), the
  // prefix of every spliced file.
  Result<std::vector<uint8_t>> read_prefix() const;

  // Re-reads the file to pick up segments appended since open (live tail).
  // A file that shrank, grew after its footer, or whose bytes already read
  // changed (rewritten in place: the checksum that ended the part read is
  // not there any more) is read again from its start.
  Status refresh();
  // How many times refresh() started over: offsets taken from the segments
  // before that point into another file.
  uint64_t generation() const;

 private:
  UltReader();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Push parser: feed bytes in any chunking, take events out. The same events
// come out whether the bytes arrive whole or one at a time; each segment is
// available as soon as its last byte has been fed.
class Demuxer {
 public:
  explicit Demuxer(ContainerLimits limits = {});
  ~Demuxer();

  struct Event {
    enum class Kind { kHeader, kMetadata, kSegment, kIndex, kEnd, kError } kind;
    StreamHeader header;          // kHeader (also starts each chained stream)
    std::string metadata;         // kMetadata
    SegmentPacket segment;        // kSegment
    std::vector<IndexEntry> index;  // kIndex (offsets from the stream's own signature)
    Status error;                 // kError: a bad chunk that was skipped (parsing goes on)
    uint64_t offset = 0;          // offset of the chunk in all the bytes fed
  };

  // Consumes all of `data`; fatal errors (not a .ult, unsupported version)
  // are returned, recoverable ones come out as kError events.
  Status feed(const uint8_t* data, size_t size);
  // Call at end of input: returns kTruncated when it ended inside a chunk
  // (whose bytes are searched for a valid chunk first, in case it was its
  // length that was damaged). kEnd means the footer arrived: the stream was
  // closed by its writer; more streams may follow (chained files).
  Status finish();
  std::optional<Event> next();

  uint64_t bytes_fed() const;
  // The bytes fed from now on are their source's from byte `offset` on (a
  // client that fetched byte ranges of a file): messages name the source's
  // offsets, not the count of bytes fed. Event offsets stay counts.
  void set_source_offset(uint64_t offset);

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// Writes a complete file: prefix + segment chunks first..last (positions in
// reader.segments(), copied byte for byte after verification) + a new index
// and footer. The segments must be consecutive (no number missing between).
Status splice_segments(const UltReader& reader, size_t first, size_t last, ByteSink& out);
// The same in memory (tests, the server).
Result<std::vector<uint8_t>> splice_segments(const UltReader& reader, size_t first, size_t last);

// The index and footer as bytes, for code that does not hold the whole file:
// a server streaming a splice (prefix + segment chunks + these bytes), a
// client that fetches a remote file's footer and index with two range
// requests (format-spec/ult.md, "Footer").
constexpr size_t kUltFooterSize = 32;  // the footer chunk: the last bytes of a closed file
// The index chunk of `entries` at `index_offset`, then a footer pointing to it.
std::vector<uint8_t> index_and_footer(const std::vector<IndexEntry>& entries, uint64_t index_offset);
uint64_t index_and_footer_size(size_t entries);
// The index offset named by the last kUltFooterSize bytes of a file; kCorrupt
// when they are not a valid footer (a live or crashed file has none).
Result<uint64_t> parse_footer(const uint8_t* bytes, size_t size);
// The entries of a whole index chunk (header, payload, checksum) that lies at
// `index_offset`: checksum verified, entries checked to lie in order before it.
Result<std::vector<IndexEntry>> parse_index_chunk(const uint8_t* bytes, size_t size, uint64_t index_offset,
                                                  const ContainerLimits& limits = {});

// What repair_file did.
struct RepairOutcome {
  bool changed = false;        // false: the file was already complete
  uint64_t kept_bytes = 0;     // the file was cut to this size before the index was appended
  uint64_t dropped_bytes = 0;  // the incomplete or bad tail that was cut off
  size_t segments = 0;
  uint64_t frames = 0;
};
// Makes a file without a valid index and footer (crashed writer, torn tail)
// valid: cuts the tail after the last complete chunk and appends index and
// footer. Refuses (and leaves the file untouched) when a problem lies before
// that point (a corrupt segment, a gap), since appending cannot fix it. Never
// run it on a file a writer is still appending to.
Result<RepairOutcome> repair_file(const std::string& path, ContainerLimits limits = {});

}  // namespace ultron
