// What `ultron eval` compares: any frame source, or (once the decoder exists)
// a .ult file decoded on the fly.
#pragma once

#include <memory>
#include <string>

#include "ultron/frame_source.h"

namespace ultron::cli {
Result<std::unique_ptr<FrameSource>> open_eval_input(const std::string& spec);
}
