// The in-memory triangle mesh every module exchanges. Flat arrays, explicit
// sizes: positions[3*i..3*i+2] is vertex i.
#pragma once

#include <array>
#include <cstddef>
#include <cstdint>
#include <optional>
#include <string>
#include <vector>

#include "ultron/status.h"

namespace ultron {

struct Mesh {
  std::vector<float> positions;     // 3 per vertex
  std::vector<uint32_t> triangles;  // 3 vertex indices per triangle, counter-clockwise = front
  std::vector<float> normals;       // empty, or 3 per vertex
  std::vector<float> uvs;           // empty, or 2 per vertex
  std::vector<uint8_t> colors;      // empty, or color_channels per vertex (0..255)
  uint8_t color_channels = 0;       // 0, 3 (RGB) or 4 (RGBA)

  size_t vertex_count() const { return positions.size() / 3; }
  size_t triangle_count() const { return triangles.size() / 3; }
  bool has_normals() const { return !normals.empty(); }
  bool has_uvs() const { return !uvs.empty(); }
  bool has_colors() const { return color_channels != 0; }
};

// A mesh of a sequence, with what the source said about it.
struct Frame {
  Mesh mesh;
  std::optional<double> time_seconds;  // from the source (e.g. PLY "comment time 1.25"), if it had one
  std::string name;                    // file name or "stdin frame 12", for messages
  uint64_t polygons_triangulated = 0;  // faces with more than three corners, fan-split
  uint64_t faces_skipped = 0;          // faces with fewer than three corners
};

struct MeshLimits {
  uint64_t max_vertices = 1ull << 26;   // 67M: far above any capture frame, far below overflow
  uint64_t max_triangles = 1ull << 27;
  uint32_t max_face_corners = 4096;     // one polygon
};

// Checks sizes agree, indices are in range, coordinates are finite and the mesh
// is not empty. Degenerate and duplicate triangles are legal (real captures have them).
Status validate_mesh(const Mesh& mesh);

// Whether some triangle has area: its corners off one line by more than a
// margin for rounding, so that a triangle this counts is one CGAL's exact
// test counts too (it may also count a few this calls flat: corner angles
// under about 1e-10). QA: a frame of collinear corners stopped an encode
// with --tolerance; such a frame is coded as it is, untracked, like a frame
// whose corners all merge into one point. For a valid mesh.
bool has_area(const Mesh& mesh);

// In how many triangles' boxes (each grown by half the median edge on every
// side) a point of the bulk of the surface's box lies, on average (the box
// of its corners' 1st to 99th percentiles, so grown; boxes clipped to it):
// what a closest-point search near the surface has to test. 0.2-2.5 on the
// captures and animations in ../shared/data, 7-8 on a flat regular grid; a
// third of a frame's triangles fanned out to one stray vertex (QA) gives 76
// and 569, and each search tests that many triangles (a 10k-vertex frame
// took 12 s to encode with --tolerance, 0.18 s without the fans). For a valid
// mesh; 0 without triangles.
double triangle_box_overlap(const Mesh& mesh);

// Axis-aligned bounds of the positions; {0,0,0},{0,0,0} for an empty mesh.
struct Bounds {
  double min[3] = {0, 0, 0};
  double max[3] = {0, 0, 0};
  double diagonal() const;
  double max_extent() const;
};
// Of the surface: the vertices some triangle uses (all of them in a mesh
// without triangles). A vertex on no face is not coded (Draco drops it) and
// is not measured (ultron eval samples faces), so it neither widens a
// segment's grid nor raises a PSNR peak (QA: two stray vertices made a
// triangle's error 8 times larger and its PSNR 17.6 dB higher).
Bounds compute_bounds(const Mesh& mesh);
// used[v] != 0 when some triangle uses vertex v; empty for a mesh without triangles.
std::vector<char> vertices_on_faces(const Mesh& mesh);

// Area-weighted vertex normals (a sliver's normal is noise, a large
// triangle's is the surface) of positions over triangles, computed in double
// for float (a Mesh's) or double positions (a deformed key's); {0, 0, 0} for
// a vertex on no triangle of non-zero area.
std::vector<std::array<double, 3>> vertex_normals(const std::vector<float>& positions,
                                                  const std::vector<uint32_t>& triangles);
std::vector<std::array<double, 3>> vertex_normals(const std::vector<double>& positions,
                                                  const std::vector<uint32_t>& triangles);

bool same_connectivity(const Mesh& a, const Mesh& b);

// A triangle's corners rotated so that its smallest index comes first: two
// faces on the same corners wound the same way rotate to the same triple,
// wound the other way to (first, third, second).
std::array<uint32_t, 3> rotated_triangle(uint32_t a, uint32_t b, uint32_t c);

// The per-vertex values (`per_vertex` of them each, as in Mesh's arrays) of
// the vertices `which`, in that order. Every index in `which` must be a
// vertex of `values` (not checked: callers pass indices they made).
template <class T>
std::vector<T> gather_vertex_values(const std::vector<T>& values, size_t per_vertex, const std::vector<uint32_t>& which) {
  std::vector<T> out;
  out.reserve(per_vertex * which.size());
  for (uint32_t v : which) out.insert(out.end(), values.begin() + per_vertex * v, values.begin() + per_vertex * (v + 1));
  return out;
}

// The vertices `which` of `mesh` (positions and attributes, in that order),
// without triangles.
Mesh gather_vertices(const Mesh& mesh, const std::vector<uint32_t>& which);

// The same attributes present (normals, colour channels) and the same UVs:
// what a frame needs to stand in a segment of the other's key frame.
bool same_attribute_layout(const Mesh& a, const Mesh& b);

// The mesh with every set of vertices that have the same position and the
// same attributes (bit for bit) merged into the first of them, and without the
// triangles that merging leaves with two corners at one point. Captures split
// their surface along texture seams into coincident copies (the tvm captures:
// 17-49 pieces a frame, one surface when merged); vertex order is otherwise
// kept. Can return a mesh without triangles (every triangle degenerate).
Mesh weld_coincident_vertices(const Mesh& mesh);

}  // namespace ultron
