// Iso-surface extraction by marching tetrahedra (six tetrahedra per grid
// cell, sharing the cell diagonal, so neighbouring cells agree on every face).
#pragma once

#include <functional>

#include "creature.h"
#include "ultron/mesh.h"

namespace ultron::sample {

struct Grid {
  Vec3 origin;
  double cell = 0;
  int nx = 0, ny = 0, nz = 0;  // cells per axis
};

// Extracts the surface f = 0, oriented so that normals point towards f > 0.
// f must be close to a distance (1-Lipschitz): blocks of cells far from the
// surface are skipped on the strength of one evaluation.
Mesh marching_tetrahedra(const std::function<double(const Vec3&)>& f, const Grid& grid);

}  // namespace ultron::sample
