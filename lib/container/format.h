// Internal: the byte layout of format-spec/ult.md version 1, shared by the
// writer, the scanner, the reader and the demuxer. Section names in comments
// refer to the spec.
#pragma once

#include <cstddef>
#include <cstdint>
#include <string>
#include <vector>

#include "ultron/container.h"
#include "ultron/status.h"

namespace ultron::ult {

// "Signature": PNG's trick, so text-mode and 7-bit transfers damage it visibly.
constexpr uint8_t kSignature[8] = {0x89, 'U', 'L', 'T', '\r', '\n', 0x1A, '\n'};
constexpr size_t kSignatureSize = 8;

// "Chunks": u32 length | u32 type | payload | u64 checksum.
constexpr size_t kChunkHeaderSize = 8;
constexpr size_t kChecksumSize = 8;
constexpr size_t kChunkOverhead = kChunkHeaderSize + kChecksumSize;
// A format limit, not a reader's choice: it also keeps the signature (read as
// a length, 0x544c5589) from ever looking like a chunk header.
constexpr uint32_t kMaxChunkPayload = 1u << 30;

constexpr uint32_t kTypeStreamHeader = make_fourcc('S', 'H', 'D', 'R');
constexpr uint32_t kTypeSegment = make_fourcc('S', 'E', 'G', 'M');
constexpr uint32_t kTypeMetadata = make_fourcc('m', 'e', 't', 'a');
constexpr uint32_t kTypeIndex = make_fourcc('s', 'i', 'd', 'x');
constexpr uint32_t kTypeFooter = make_fourcc('f', 'o', 'o', 't');

constexpr uint16_t kVersionMajor = 1;
constexpr uint16_t kVersionMinor = 0;

constexpr size_t kStreamHeaderFixedSize = 32;  // before the codec config
constexpr size_t kSegmentFixedSize = 32;       // before the timestamp deltas
constexpr size_t kIndexEntrySize = 44;
constexpr size_t kIndexFixedSize = 8;  // the entry count
constexpr size_t kFooterPayloadSize = 16;
constexpr size_t kFooterChunkSize = kChunkOverhead + kFooterPayloadSize;
constexpr uint8_t kFooterMagic[8] = {'U', 'L', 'T', '-', 'F', 'O', 'O', 'T'};
// The smallest file a reader can meet: signature + an empty-config stream header.
constexpr size_t kMinFileSize = kSignatureSize + kChunkOverhead + kStreamHeaderFixedSize;

inline uint32_t load_u32(const uint8_t* p) {
  return static_cast<uint32_t>(p[0]) | static_cast<uint32_t>(p[1]) << 8 | static_cast<uint32_t>(p[2]) << 16 |
         static_cast<uint32_t>(p[3]) << 24;
}
inline uint64_t load_u64(const uint8_t* p) {
  return static_cast<uint64_t>(load_u32(p)) | static_cast<uint64_t>(load_u32(p + 4)) << 32;
}

// Resynchronisation hashes every candidate chunk it meets. Bytes crafted so
// that candidates follow each other every few bytes, each claiming a long
// chunk, make that quadratic (1 MB of them: 12 s, 10 MB a hundred times that).
// The resynchronisations of one stream together hash at most this many bytes
// by the time one reaches `at` (bytes from the start of the stream): the
// largest chunk, plus 16 bytes per byte. Counted per stream, not per resync:
// else every small valid chunk between two crafted runs would buy another
// gigabyte. A candidate past the allowance is skipped unhashed; damage alone
// never comes near it (a candidate needs one of five type codes and a
// plausible length).
inline uint64_t resync_hash_allowance(uint64_t at) { return uint64_t(kMaxChunkPayload) + kChunkOverhead + 16 * at; }

// ---- chunk.cpp ----
struct ChunkHeader {
  uint32_t length = 0;  // payload bytes
  uint32_t type = 0;
  uint64_t total() const { return kChunkOverhead + static_cast<uint64_t>(length); }
};
ChunkHeader parse_chunk_header(const uint8_t* p);  // 8 bytes
bool is_signature(const uint8_t* p);               // 8 bytes
bool is_known_type(uint32_t type);
bool is_critical(uint32_t type);  // first letter uppercase
// Four ASCII letters and a length within the bounds of its type (and limits).
bool plausible_header(const ChunkHeader& h, const ContainerLimits& limits);
// Where resynchronisation looks closer (8 bytes): a signature, or a known
// type with a plausible length. Unknown types are not candidates: four
// letters turn up in payloads far too often.
bool resync_candidate(const uint8_t* p, const ContainerLimits& limits);
uint64_t chunk_checksum(uint32_t type, const uint8_t* payload, size_t size);
// Compares the stored checksum with the computed one; fuzzing builds skip it.
bool checksum_matches(const uint8_t* chunk, size_t size);
// Appends a whole chunk.
void append_chunk(std::vector<uint8_t>& out, uint32_t type, const uint8_t* payload, size_t size);
// "segment 3 at byte 81234", "stream header at byte 8", "chunk 'abcd' at byte 90".
std::string chunk_label(const ChunkHeader& h, const uint8_t* payload, size_t available, uint64_t offset);
// "; bytes A-B skipped": what recovery says it passed over, in every reader's words.
std::string skipped_bytes(uint64_t first, uint64_t last);

// A reserved field must be zero. In a file of a minor version this reader
// implements a set bit is damage (kCorrupt); in a newer one it is a feature
// this reader does not know (kUnsupported).
Status check_reserved(const std::string& what, const char* name, uint64_t value, uint16_t file_minor);

// ---- stream_header.cpp ----
Status check_stream_header(const StreamHeader& header, const ContainerLimits& limits);
std::vector<uint8_t> encode_stream_header(const StreamHeader& header);
// Also returns the file's minor format version, which later checks need.
Result<StreamHeader> decode_stream_header(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                          const std::string& what, uint16_t* file_minor);

// ---- segment_header.cpp ----
// The fixed part of a segment chunk's payload: enough to index it.
struct SegmentFixed {
  uint64_t number = 0;
  uint64_t first_frame = 0;
  uint32_t frame_count = 0;
  int64_t first_timestamp = 0;
};
// `fixed` holds the first kSegmentFixedSize bytes of a payload of `payload_size` bytes.
Result<SegmentFixed> decode_segment_fixed(const uint8_t* fixed, uint64_t payload_size, const ContainerLimits& limits,
                                          uint16_t file_minor, const std::string& what);
Status check_segment_info(const SegmentInfo& info, const ContainerLimits& limits);
// Appends the container header of a segment payload (fixed part and deltas).
void encode_segment_header(const SegmentInfo& info, std::vector<uint8_t>& out);
// Fills `info` from a segment payload and returns where the codec payload starts.
Result<size_t> decode_segment_info(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                   uint16_t file_minor, const std::string& what, SegmentInfo* info);
Result<SegmentPacket> decode_segment(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                     uint16_t file_minor, const std::string& what);
// The same from a whole (verified) chunk, whose buffer becomes the payload.
Result<SegmentPacket> decode_segment_chunk(std::vector<uint8_t> chunk, const ContainerLimits& limits,
                                           uint16_t file_minor, const std::string& what);
IndexEntry entry_for(const SegmentFixed& s, uint64_t offset, uint64_t chunk_size);

// ---- index.cpp ----
std::vector<uint8_t> encode_index(const std::vector<IndexEntry>& entries);
Result<std::vector<IndexEntry>> decode_index(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                             const std::string& what);
std::vector<uint8_t> encode_footer(uint64_t index_offset);
// The index offset, or an error when the payload is not a footer.
Result<uint64_t> decode_footer(const uint8_t* payload, size_t size, const std::string& what);
// Appends the index chunk (at `index_offset`) and the footer chunk.
void append_index_and_footer(std::vector<uint8_t>& out, const std::vector<IndexEntry>& entries, uint64_t index_offset);
// Empty when `next` may follow `prev` in one stream (numbers consecutive,
// frames follow on, first timestamps non-decreasing), else why not.
std::string sequence_error(const IndexEntry& prev, const IndexEntry& next);
// Empty when the entries describe segment chunks that can all lie in
// [begin, end) of a file in order, else the first reason they cannot.
std::string index_layout_error(const std::vector<IndexEntry>& entries, uint64_t begin, uint64_t end,
                               const ContainerLimits& limits);
// Empty when the index lists every entry of `seen` as it is (and, when
// `complete`, nothing else), else the first difference. A walk that skipped a
// corrupt segment is not complete: the index rightly still lists it.
std::string index_mismatch(const std::vector<IndexEntry>& index, const std::vector<IndexEntry>& seen, bool complete);

}  // namespace ultron::ult
