// PLY input and output. The reader takes ascii, binary little- and big-endian,
// any scalar type, and skips what it does not know. A stream of concatenated
// PLY files is a frame stream: PlyStreamReader returns one frame per call and
// never needs bytes of the next frame to finish the current one.
#pragma once

#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ultron/byte_source.h"
#include "ultron/mesh.h"

namespace ultron {

class PlyStreamReader {
 public:
  explicit PlyStreamReader(ByteSource& source, MeshLimits limits = {});
  ~PlyStreamReader();
  PlyStreamReader(const PlyStreamReader&) = delete;
  PlyStreamReader& operator=(const PlyStreamReader&) = delete;

  // The next frame; std::nullopt at a clean end (end of stream before any byte
  // of a new frame, whitespace aside). Errors name the source and byte offset.
  Result<std::optional<Frame>> next();

  uint64_t frames_read() const;
  uint64_t bytes_consumed() const;

 private:
  struct Impl;
  std::unique_ptr<Impl> impl_;
};

// One PLY from memory or a file; bytes after the mesh (other than whitespace) are an error.
Result<Frame> read_ply(const uint8_t* data, size_t size, const std::string& name, MeshLimits limits = {});
Result<Frame> read_ply_file(const std::string& path, MeshLimits limits = {});

enum class PlyFormat { kBinaryLittleEndian, kAscii };

struct PlyWriteOptions {
  PlyFormat format = PlyFormat::kBinaryLittleEndian;
  std::optional<double> time_seconds;  // written as "comment time <seconds>"
};

std::vector<uint8_t> write_ply(const Mesh& mesh, const PlyWriteOptions& options = {});
Status write_ply_file(const std::string& path, const Mesh& mesh, const PlyWriteOptions& options = {});

}  // namespace ultron
