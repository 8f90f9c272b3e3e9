// Which key-frame vertex each of Draco's decoded points is. Draco reorders
// points and gives no map back, so the encoder finds it: a decoded point's
// grid position names its vertex when no other vertex shares that grid cell;
// coincident vertices are told apart by the faces around them (a decoded face
// whose two corners are known leaves one candidate for the third).
#pragma once

#include <cstdint>
#include <vector>

#include "ultron/status.h"

namespace ultron::codec {

// source_q / decoded_q: 3 grid values per vertex / point. Faces are vertex /
// point index triples. The result maps each decoded point to a source vertex
// (several points may map to one vertex: Draco splits non-manifold vertices).
Result<std::vector<uint32_t>> match_decoded_points(const std::vector<int32_t>& source_q,
                                                   const std::vector<uint32_t>& source_triangles,
                                                   const std::vector<int32_t>& decoded_q,
                                                   const std::vector<uint32_t>& decoded_triangles);

}  // namespace ultron::codec
