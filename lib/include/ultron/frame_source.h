// Where frames come from: a directory (natural sort), a printf pattern
// (frame_%05d.ply), a list of files, or a PLY stream ("-" for stdin).
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ultron/byte_source.h"
#include "ultron/mesh.h"

namespace ultron {

class FrameSource {
 public:
  virtual ~FrameSource() = default;
  // The next frame, or std::nullopt when the source is exhausted.
  virtual Result<std::optional<Frame>> next() = 0;
  virtual std::string describe() const = 0;
  // Number of frames when known up front (files), else nullopt (streams).
  virtual std::optional<size_t> size_hint() const { return std::nullopt; }
};

// inputs: one directory, one pattern containing '%', "-", or one or more files.
Result<std::unique_ptr<FrameSource>> open_frame_source(const std::vector<std::string>& inputs,
                                                       MeshLimits limits = {});
// The files open_frame_source(inputs) reads, in order (none for "-"), so that
// a command can refuse to write over one of them.
Result<std::vector<std::string>> frame_files(const std::vector<std::string>& inputs);
// A PLY stream from any byte source (a socket, a pipe); takes ownership.
std::unique_ptr<FrameSource> make_ply_stream_source(std::unique_ptr<ByteSource> bytes, MeshLimits limits = {});

// Lists the mesh files (.ply, .obj) of a directory in natural order
// (frame_2 before frame_10).
Result<std::vector<std::string>> list_mesh_files(const std::string& directory);
bool natural_less(const std::string& a, const std::string& b);

}  // namespace ultron
