// Small meshes for tests, with every attribute kind.
#pragma once

#include <string>
#include <vector>

#include "ultron/mesh.h"

namespace ultron::test {

// A unit cube, 8 vertices, 12 triangles, outward-facing.
Mesh cube();
// The cube with per-vertex normals, UVs and RGBA colours.
Mesh cube_with_attributes();
// The square [0,1]^2 at z = `z`, two triangles.
Mesh square(float z = 0.f);
// A w x h grid of quads in the plane z = 0 (triangulated), spacing 1/w.
Mesh grid(int w, int h);
// grid(w, w) with RGB colours, its left half red and its right half blue,
// split along x = 0.5 into coincident copies of different colours (a seam,
// as captures split their colours along texture seams).
Mesh seamed_grid(int w);

// Pointers to each frame, as encode_segment takes them.
std::vector<const Mesh*> pointers(const std::vector<Mesh>& frames);

// Bytes of a file or string.
std::vector<uint8_t> bytes_of(const std::string& s);
std::string temp_dir(const std::string& name);

}  // namespace ultron::test
