// Synthetic .ult files for the container tests: the codec does not exist
// yet, so payloads are deterministic pseudo-random bytes.
#pragma once

#include <cstdint>
#include <string>
#include <vector>

#include "ultron/container.h"

namespace ultron::test {

StreamHeader test_header();
// Deterministic bytes for segment `number` (what a codec would put there).
std::vector<uint8_t> test_payload(uint64_t number, size_t size);
// Segment `number` with `frames` frames from `first_frame`, 1/30 s apart in
// ticks of 1/90000 s (with a jitter, so the deltas are not all equal).
SegmentPacket test_segment(uint64_t number, uint64_t first_frame, uint32_t frames, size_t payload_size);

struct FileSpec {
  size_t segments = 4;
  uint64_t first_number = 0;
  std::vector<uint32_t> frames = {3, 1, 5, 2};   // per segment, cycled
  std::vector<size_t> payload = {40, 0, 75, 9};  // per segment, cycled
  std::vector<std::string> metadata = {R"({"source":"test","licence":"CC0"})", "{}"};
  bool close = true;
};
struct TestFile {
  std::vector<uint8_t> bytes;
  std::vector<SegmentPacket> segments;
  std::vector<IndexEntry> index;  // as the writer recorded it
  uint64_t data_end = 0;          // end of the last segment chunk (where the index starts)
};
TestFile make_file(const FileSpec& spec = {});

// The segment chunk bytes of entry `e` in `bytes`.
std::vector<uint8_t> slice(const std::vector<uint8_t>& bytes, uint64_t offset, uint64_t size);
// `bytes` with `n` pseudo-random bytes inserted at `at` (garbage between chunks).
std::vector<uint8_t> with_garbage(const std::vector<uint8_t>& bytes, uint64_t at, size_t n);
// A whole chunk with a valid checksum (for files built by hand).
std::vector<uint8_t> chunk(const std::string& type, const std::vector<uint8_t>& payload);
// Rewrites the checksum of the chunk at `offset` after its payload was edited.
void reseal_chunk(std::vector<uint8_t>& bytes, uint64_t offset);
void put_u64(std::vector<uint8_t>& bytes, uint64_t offset, uint64_t value);
void put_u32(std::vector<uint8_t>& bytes, uint64_t offset, uint32_t value);

std::string temp_path(const std::string& name);
void write_file(const std::string& path, const std::vector<uint8_t>& bytes);
std::vector<uint8_t> read_file(const std::string& path);

// Every event of a demuxer fed `bytes` in pieces of the given sizes (cycled;
// empty: all at once), as one line of text each, plus finish()'s status.
std::vector<std::string> demux_events(const std::vector<uint8_t>& bytes, const std::vector<size_t>& pieces,
                                      ContainerLimits limits = {});

}  // namespace ultron::test
