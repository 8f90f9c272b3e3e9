#include "ultron/sample.h"

#include "sample_internal.h"

namespace ultron {

Mesh make_sample_frame(const SampleOptions& options, size_t index) {
  const double t = static_cast<double>(index) / options.fps;
  if (options.kind == SampleKind::kConstant) return sample::constant_sample_frame(t, options.detail);
  return sample::varying_sample_frame(t, index + options.remesh_seed * 0x9E3779B9ull, options.detail);
}

Result<SampleKind> parse_sample_kind(const std::string& name) {
  if (name == "constant") return SampleKind::kConstant;
  if (name == "varying") return SampleKind::kVarying;
  return invalid_argument("unknown sample kind '" + name + "' (expected constant or varying)");
}

}  // namespace ultron
