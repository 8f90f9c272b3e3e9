// The segment codec (normative text: format-spec/codec.md). A segment is a
// key frame and the frames that share its connectivity. Its payload holds
// the key frame as one Draco bitstream (connectivity and key attributes,
// positions on the segment's grid) and every other frame's positions as
// integers on the same grid, predicted from what the decoder already has and
// range coded. Decoding is exact on the grid: every decoded position equals
// the encoder's quantized position.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <vector>

#include "ultron/mesh.h"
#include "ultron/status.h"

namespace ultron {

// Four-character code of this codec in the .ult stream header ("USC1").
constexpr uint32_t kSegmentCodecId = 0x31435355u;
constexpr uint16_t kSegmentCodecVersion = 4;

enum class GridMode {
  // Step = the finest of Draco's per-frame steps at --qp over the segment's
  // frames, so no frame has a larger error than per-frame Draco at that qp.
  kFinestFrame,
  // Step = --qp bits over the segment's bounding box (the paper's choice).
  kSegmentBox,
};

// Draco's entropy coder sizes a histogram by the largest quantized value, so
// UVs of q bits cost 2^q counters whatever the mesh: at 30 bits about 4 GB and
// tens of seconds (fuzz/README.md, finding 7). 24 bits (72 MB) is the most we
// ask of it.
constexpr int kMaxUvBits = 24;

struct CodecOptions {
  int position_bits = 10;     // --qp
  int uv_bits = 11;           // --qt, 1..kMaxUvBits
  int normal_bits = 8;        // --qn
  int compression_level = 7;  // Draco's -cl for the key frame (0..10)
  GridMode grid = GridMode::kFinestFrame;
  // A live segment's grid is fixed by its key frame: the key's box grown by
  // this share of its largest extent on every side. Frames that leave it
  // start a new segment.
  double grid_margin = 0.25;
  // Frames added as PositionCoding::kOnSurface (tracked frames): bits one
  // square grid step of distance along the surface normal is worth
  // (--tracked-lambda; larger is closer to the frame and more bytes). 0 codes
  // them exactly, like input frames.
  double surface_lambda = 20;
};

// How SegmentEncoder::add may code a frame's positions.
enum class PositionCoding {
  // Each coordinate on its own grid cell: the decoder returns the frame as
  // quantized (input frames).
  kExact,
  // The frame stands for a surface (a tracked frame: the key deformed onto
  // the real one), so coordinates may take a neighbouring grid value where
  // that costs fewer bits than the distance it adds along the surface's
  // normal (CodecOptions::surface_lambda; at most one step per coordinate).
  kOnSurface,
};

// The box and finest per-frame extent of frames known in advance (a batch),
// so that the grid fits them all: what SegmentEncoder::start takes instead
// of guessing from the key frame.
struct SegmentBounds {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  double finest_extent = 0;  // the smallest per-frame largest-extent
};
SegmentBounds bounds_of(const std::vector<const Mesh*>& frames);

struct SegmentStats {
  uint32_t frames = 0;
  uint32_t key_vertices = 0;   // decoded key frame (Draco may split or drop vertices)
  uint32_t key_triangles = 0;
  size_t key_bytes = 0;        // the Draco bitstream
  size_t position_bytes = 0;   // frames 1.. positions
  size_t attribute_bytes = 0;  // per-frame normals and colours
  int grid_bits = 0;
  double grid_step = 0;
  bool uvs = false, normals = false;  // what the frames carry besides positions
  int color_channels = 0;
};

struct EncodedSegment {
  std::vector<uint8_t> payload;
  SegmentStats stats;
  // Which input vertex each decoded vertex is (decoded vertex order is
  // Draco's; several decoded vertices may share an input vertex when Draco
  // splits a non-manifold vertex).
  std::vector<uint32_t> source_vertex;
};

// What SegmentEncoder::start refuses of the options whatever the frames:
// checked by the stream encoder before its first frame, too.
Status check_codec_options(const CodecOptions& options);

// What SegmentEncoder::start refuses of a key frame before coding it: not a
// valid mesh, no triangle with three different corners, or a box its grid
// cannot span at this --qp. Cheap (no Draco): the stream encoder asks it of
// a frame before the frame can become a key, whose coding runs on another core.
Status check_key_frame(const Mesh& key, const CodecOptions& options);

// Codes a segment frame by frame, each frame when it arrives, so that closing
// the segment only flushes. Holds three frames of predictor state, not the
// frames.
class SegmentEncoder {
 public:
  // Encodes the key frame (Draco) and fixes the grid: from `bounds` when the
  // frames are known in advance, else from the key frame and grid_margin.
  static Result<std::unique_ptr<SegmentEncoder>> start(const Mesh& key, const CodecOptions& options,
                                                       const SegmentBounds* bounds = nullptr);
  ~SegmentEncoder();
  // Ok when `frame` can join: the key's vertex count, triangles, attribute
  // layout and UVs, finite, and every vertex on the segment's grid.
  Status accepts(const Mesh& frame) const;
  Status add(const Mesh& frame, PositionCoding coding = PositionCoding::kExact);
  uint32_t frames() const;
  // The payload; the encoder is done.
  Result<EncodedSegment> finish();

 private:
  SegmentEncoder();
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// frames[0] is the key frame; the others must be accepted by it (see
// SegmentEncoder::accepts). The grid fits all of them. `coding`, when not
// empty, has one entry per frame (frame 0's is not used): how each frame's
// positions are coded; else every frame is coded exactly.
Result<EncodedSegment> encode_segment(const std::vector<const Mesh*>& frames, const CodecOptions& options,
                                      const std::vector<PositionCoding>& coding = {});

struct SegmentDecodeLimits {
  uint32_t max_frames = 1u << 16;
  uint32_t max_vertices = 1u << 24;
  uint32_t max_triangles = 1u << 25;
};

// Decodes a payload of `frame_count` frames (the container's count; a
// payload that disagrees is corrupt). Rejects truncated payloads and trailing
// bytes.
Result<std::vector<Mesh>> decode_segment(const uint8_t* payload, size_t size, uint32_t frame_count,
                                         const SegmentDecodeLimits& limits = {});

// What a payload's header says, without decoding it (for `ultron info`).
Result<SegmentStats> inspect_segment(const uint8_t* payload, size_t size);

// The key frame's Draco bitstream: a plain .drc that stock draco_decoder reads.
Result<std::vector<uint8_t>> extract_key_frame(const uint8_t* payload, size_t size);

// Stream-level codec configuration (the .ult stream header's codec config).
std::vector<uint8_t> encode_codec_config(const CodecOptions& options);
Result<CodecOptions> decode_codec_config(const uint8_t* data, size_t size);

}  // namespace ultron
