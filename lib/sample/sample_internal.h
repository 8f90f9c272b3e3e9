#pragma once

#include <cstdint>

#include "ultron/mesh.h"

namespace ultron::sample {
Mesh constant_sample_frame(double t, double detail);
Mesh varying_sample_frame(double t, uint64_t frame, double detail);
}  // namespace ultron::sample
