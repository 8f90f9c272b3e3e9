// Wavefront OBJ input and output. Corners that pair one position with
// different texture coordinates or normals become distinct vertices (as glTF
// does), so every attribute is per vertex.
#pragma once

#include <string>
#include <vector>

#include "ultron/mesh.h"

namespace ultron {

Result<Frame> read_obj(const char* text, size_t size, const std::string& name, MeshLimits limits = {});
Result<Frame> read_obj_file(const std::string& path, MeshLimits limits = {});

std::string write_obj(const Mesh& mesh);
Status write_obj_file(const std::string& path, const Mesh& mesh);

// Dispatches on the extension (.ply or .obj, case-insensitive).
Result<Frame> read_mesh_file(const std::string& path, MeshLimits limits = {});
Status write_mesh_file(const std::string& path, const Mesh& mesh, std::optional<double> time_seconds = {});

}  // namespace ultron
