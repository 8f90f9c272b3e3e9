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
  // The output is replaced before the first frame (a viewer following it sees
  // the stream begin): not for tcp-connect, whose connection may yet be
  // refused, which would leave nothing where a file was.
  bool open_output_at_once = false;
};

// Blocking reads of a live input return kCancelled once `stop` is raised.
Result<EncodeInput> open_encode_input(const std::vector<std::string>& inputs, StopSignal& stop);

// Where the .ult goes. A file is created (truncated) only by open(): from a
// file input once the first frame is encoded, so that a run that fails
// before (no such input, a bad first frame) leaves a file that was there as
// it was; from a live input as soon as the options are known to be good, so
// that a viewer following the file sees the new stream begin. Until then what
// is written waits in memory. Streams (stdout, TCP) are open from the start:
// they hold nothing to lose, and a listener that is not there is said at once.
class EncodeOutput : public ByteSink {
 public:
  static Result<std::unique_ptr<EncodeOutput>> open_spec(const std::string& spec);
  // A file only, whatever its name.
  static Result<std::unique_ptr<EncodeOutput>> open_file(const std::string& path);
  // The --log-decisions file, or stdout for "-": text, so a terminal is fine.
  static Result<std::unique_ptr<EncodeOutput>> open_log(const std::string& spec);
  Status open();
  Status write(const uint8_t* data, size_t size) override;
  // The first write that failed, if any.
  const Status& write_failure() const { return write_failure_; }
  Status flush() override;

 private:
  std::string path_;
  std::unique_ptr<ByteSink> sink_;
  std::vector<uint8_t> waiting_;
  Status write_failure_;
};

// Refuses an output that is one of the input frames (-i cc/ -o cc/frame_00000.ply);
// `option` names it in the error.
Status check_output_is_not_input(const std::string& output, const std::vector<std::string>& inputs,
                                 const std::string& option = "-o");

}  // namespace ultron::cli
