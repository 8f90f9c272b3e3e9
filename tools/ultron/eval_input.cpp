#include "eval_input.h"

namespace ultron::cli {

Result<std::unique_ptr<FrameSource>> open_eval_input(const std::string& spec) { return open_frame_source({spec}); }

}  // namespace ultron::cli
