// The key frame as one Draco bitstream, and the map from Draco's decoded
// points back to the key frame's vertices. Draco reorders points (Edgebreaker
// traversal), splits non-manifold vertices and drops unreferenced vertices and
// degenerate faces: the *decoded* key frame is the reference of the segment,
// and the encoder codes every other frame in its point order.
#pragma once

#include <cstdint>
#include <vector>

#include "segment_grid.h"
#include "ultron/mesh.h"

namespace ultron::codec {

// What the Draco bitstream carries besides positions: texture coordinates
// (constant over a segment). Normals and colours, which may change from
// frame to frame, have their own streams.
struct KeyFrameContent {
  bool uvs = false;
  int uv_bits = 11;
};

struct DecodedKeyFrame {
  std::vector<int32_t> positions;   // on the segment grid, 3 per point
  std::vector<uint32_t> triangles;  // point indices
  std::vector<float> uvs;           // 2 per point, when carried
  size_t point_count() const { return positions.size() / 3; }
};

struct EncodedKeyFrame {
  std::vector<uint8_t> bytes;
  DecodedKeyFrame decoded;
  std::vector<uint32_t> source_vertex;  // decoded point -> key frame vertex
};

// compression_level follows draco_encoder's -cl (0..10).
Result<EncodedKeyFrame> encode_key_frame(const Mesh& key, const SegmentGrid& grid, const KeyFrameContent& content,
                                         int compression_level);

struct KeyFrameLimits {
  uint32_t max_points = 1u << 24;
  uint32_t max_triangles = 1u << 25;
};

Result<DecodedKeyFrame> decode_key_frame(const uint8_t* data, size_t size, const SegmentGrid& grid,
                                         const KeyFrameContent& content, const KeyFrameLimits& limits);

// True when the triangle lists (3 indices a face, wound in corner order) hold
// the same faces, as multisets with their winding, except that two faces on
// the same three vertices wound both ways in `want` (a zero-volume fin) may
// come back in `got` wound alike: what Edgebreaker does to such a pair.
bool same_faces_but_fin_windings(const std::vector<uint32_t>& want, const std::vector<uint32_t>& got);

}  // namespace ultron::codec
