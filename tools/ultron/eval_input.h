// What `ultron eval` compares: any frame source, or (once the decoder exists)
// a .ult file decoded on the fly.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ultron/frame_source.h"

namespace ultron::cli {
// A .ult that is damaged or ends without its footer is measured up to what
// decodes (its complete segments), as `ultron decode` writes them; each of
// its problems goes to `problems`, so that eval says so and exits 1 as
// decode does (QA: eval of a torn file exited 0 without a word).
Result<std::unique_ptr<FrameSource>> open_eval_input(const std::string& spec, std::vector<std::string>* problems);
}
