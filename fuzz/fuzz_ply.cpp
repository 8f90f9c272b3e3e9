// read_ply on arbitrary bytes: an error or a well-formed mesh, never a crash.
// A mesh it returns is written back (binary and ascii) and must read back
// identically.
#include "fuzz_util.h"
#include "ultron/ply.h"

using namespace ultron;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<Frame> frame = read_ply(data, size, "fuzz.ply");
  if (!frame.ok()) {
    fuzz::check_error(frame.status());
    return 0;
  }
  const Mesh& m = frame->mesh;
  fuzz::check_mesh_read(m);
  for (PlyFormat format : {PlyFormat::kBinaryLittleEndian, PlyFormat::kAscii}) {
    PlyWriteOptions o;
    o.format = format;
    o.time_seconds = frame->time_seconds;
    const std::vector<uint8_t> bytes = write_ply(m, o);
    Result<Frame> back = read_ply(bytes.data(), bytes.size(), "written.ply");
    FUZZ_CHECK(back.ok(), back.status().message());
    // NaN normals and UVs (PLY does not forbid them) need not keep their bits in ascii.
    if (format == PlyFormat::kAscii && validate_mesh(m).ok()) FUZZ_CHECK(fuzz::same_mesh(m, back->mesh));
    if (format == PlyFormat::kBinaryLittleEndian) FUZZ_CHECK(fuzz::same_mesh(m, back->mesh));
    FUZZ_CHECK(back->time_seconds.has_value() == frame->time_seconds.has_value());
  }
  return 0;
}
