// Where frames go: a directory (frame_%05d.ply, numbered by frame index), a
// printf pattern (out/f_%04d.obj: the extension picks PLY or OBJ), or a PLY
// stream ("-" for stdout, flushed after every frame so a reader sees it at once).
#pragma once

#include <memory>
#include <optional>
#include <string>

#include "ultron/mesh.h"

namespace ultron {

class FrameSink {
 public:
  virtual ~FrameSink() = default;
  virtual Status write(uint64_t frame_index, const Mesh& mesh, std::optional<double> time_seconds) = 0;
  virtual std::string describe() const = 0;
};

struct FrameSinkOptions {
  bool ascii = false;  // PLY format for files and streams
};

// A directory is created when it does not exist and the spec has no '%'.
Result<std::unique_ptr<FrameSink>> open_frame_sink(const std::string& spec, FrameSinkOptions options = {});
// A PLY stream on a file descriptor it does not own.
std::unique_ptr<FrameSink> make_ply_stream_sink(int fd, std::string name, FrameSinkOptions options = {});

}  // namespace ultron
