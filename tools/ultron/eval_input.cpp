#include "eval_input.h"

#include <deque>
#include <optional>

#include "cli_util.h"
#include "ultron/decoder.h"

namespace ultron::cli {
namespace {

// The frames of a .ult in order, one segment decoded at a time.
class UltFrameSource : public FrameSource {
 public:
  UltFrameSource(std::string path, std::unique_ptr<SegmentReader> reader)
      : path_(std::move(path)), reader_(std::move(reader)) {}
  Result<std::optional<Frame>> next() override {
    while (pending_.empty()) {
      if (next_segment_ >= reader_->segment_count()) return std::optional<Frame>();
      auto frames = reader_->decode(next_segment_++);
      if (!frames.ok()) return frames.status().with_context(path_);
      for (DecodedFrame& f : *frames) pending_.push_back(std::move(f));
    }
    // A segment a scan found damaged is not in the list: its frames are
    // missing, and the ones after it would pair with the wrong frames. (The
    // first frame need not be 0: a cut keeps the numbers.)
    const uint64_t index = pending_.front().index;
    if (next_frame_ && index != *next_frame_)
      return corrupt(path_ + ": frames " + std::to_string(*next_frame_) + " to " + std::to_string(index - 1) +
                     " are missing (a damaged segment)");
    next_frame_ = index + 1;
    Frame out;
    out.mesh = std::move(pending_.front().mesh);
    out.time_seconds = pending_.front().time_seconds;
    out.name = path_ + " frame " + std::to_string(pending_.front().index);
    pending_.pop_front();
    return std::optional<Frame>(std::move(out));
  }
  std::string describe() const override { return path_; }

 private:
  std::string path_;
  std::unique_ptr<SegmentReader> reader_;
  size_t next_segment_ = 0;
  std::optional<uint64_t> next_frame_;
  std::deque<DecodedFrame> pending_;
};

bool is_ult(const std::string& s) { return s.size() > 4 && s.compare(s.size() - 4, 4, ".ult") == 0; }

}  // namespace

Result<std::unique_ptr<FrameSource>> open_eval_input(const std::string& spec, std::vector<std::string>* problems) {
  if (is_ult(spec)) {
    ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<SegmentReader> reader, SegmentReader::open(spec));
    for (const ChunkProblem& p : reader->container().problems()) problems->push_back(spec + ": " + p.message);
    // As decode: a problem said already why there is no footer (another
    // stream after the first, QA: "not closed" of a closed first stream).
    if (!reader->container().has_footer() && reader->container().problems().empty())
      problems->push_back(not_closed(spec, "measured").message());
    return std::unique_ptr<FrameSource>(std::make_unique<UltFrameSource>(spec, std::move(reader)));
  }
  return open_frame_source({spec});
}

}  // namespace ultron::cli
