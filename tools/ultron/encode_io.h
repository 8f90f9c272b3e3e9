// Where `ultron encode` reads frames from and writes its .ult to: files,
// stdin/stdout, or TCP (tcp://HOST:PORT listens for a producer,
// tcp-connect://HOST:PORT connects to one; -o tcp://HOST:PORT connects to a
// listener).
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "ultron/container.h"
#include "ultron/frame_source.h"
#include "ultron/stop_signal.h"

namespace ultron::cli {

struct EncodeInput {
  std::unique_ptr<FrameSource> frames;
  bool live = false;  // a stream (stdin, TCP): frames without a time get their arrival time
};

// Blocking reads of a live input return kCancelled once `stop` is raised.
Result<EncodeInput> open_encode_input(const std::vector<std::string>& inputs, StopSignal& stop);
Result<std::unique_ptr<ByteSink>> open_encode_output(const std::string& spec);

}  // namespace ultron::cli
