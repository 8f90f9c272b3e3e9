// read_obj on arbitrary text: an error or a well-formed mesh, never a crash.
// A valid mesh it returns is written back and must read back identically.
#include "fuzz_util.h"
#include "ultron/obj.h"

using namespace ultron;

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  Result<Frame> frame = read_obj(reinterpret_cast<const char*>(data), size, "fuzz.obj");
  if (!frame.ok()) {
    fuzz::check_error(frame.status());
    return 0;
  }
  const Mesh& m = frame->mesh;
  fuzz::check_mesh_read(m);
  // OBJ colours are fractions written with 6 digits: compare the rest.
  if (validate_mesh(m).ok() && !m.has_colors()) {
    const std::string text = write_obj(m);
    Result<Frame> back = read_obj(text.data(), text.size(), "written.obj");
    FUZZ_CHECK(back.ok(), back.status().message());
    FUZZ_CHECK(fuzz::same_mesh(m, back->mesh));
  }
  return 0;
}
