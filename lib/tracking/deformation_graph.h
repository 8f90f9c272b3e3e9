// An embedded deformation graph (Sumner et al. 2007) on a key frame: a few
// hundred nodes spread over the surface, each with an affine transform;
// every vertex follows a blend of its nearest nodes. Registration solves for
// the node transforms instead of the vertices (nodes << vertices).
#pragma once

#include <array>
#include <cstdint>
#include <vector>

#include "ultron/mesh.h"
#include "ultron/tracking.h"

namespace ultron::tracking {

constexpr int kNodesPerVertex = 4;

struct DeformationGraph {
  std::vector<std::array<double, 3>> nodes;          // rest positions g_j
  std::vector<std::vector<uint32_t>> neighbours;     // node graph (symmetric)
  // Per vertex: the influencing nodes and weights (summing to 1).
  std::vector<std::array<uint32_t, kNodesPerVertex>> vertex_nodes;
  std::vector<std::array<double, kNodesPerVertex>> vertex_weights;
  double spacing = 0;  // typical distance between neighbouring nodes
  size_t size() const { return nodes.size(); }
};

// Node j's transform: x -> R (x - g_j) + g_j + t, R a rotation.
struct NodeTransform {
  std::array<double, 9> a = {1, 0, 0, 0, 1, 0, 0, 0, 1};  // R, row-major
  std::array<double, 3> t = {0, 0, 0};
};

// Nodes by geodesic (mesh-edge) farthest-point style sampling: about
// `target_nodes` nodes; each vertex is assigned to the node that reaches it
// first along edges, node neighbours are regions that touch, and vertex
// weights use the nearest nodes among its region and the regions around it.
DeformationGraph build_deformation_graph(const Mesh& key, size_t target_nodes);
// The target_nodes the tracker asks for a key made from a frame of
// `frame_vertices` vertices: one node per options.vertices_per_node of them,
// within [min_nodes, max_nodes].
size_t graph_nodes_for(size_t frame_vertices, const TrackerOptions& options);

// Each key triangle's area normal turned by the rotations of the nodes
// nearest its corners: where the triangle faces if it turns with its
// neighbourhood. A part that turned over (a swinging skirt, a hand) faces
// away from its key normal without being folded; a fold faces away from
// this one.
std::vector<std::array<double, 3>> turned_triangle_normals(const DeformationGraph& graph,
                                                           const std::vector<NodeTransform>& transforms, const Mesh& key);

// Applies the node transforms to the key frame's vertices.
void deform_vertices(const DeformationGraph& graph, const std::vector<NodeTransform>& transforms, const Mesh& key,
                     std::vector<double>* out_positions);

}  // namespace ultron::tracking
