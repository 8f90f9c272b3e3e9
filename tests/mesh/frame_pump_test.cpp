// FramePump: frames in order, a bounded queue, block or drop when full, and
// a reader that always stops (end, error, stop request, early destruction).
#include <gtest/gtest.h>

#include <atomic>
#include <thread>

#include "mesh/test_meshes.h"
#include "ultron/frame_pump.h"
#include "ultron/stop_signal.h"

namespace ultron {
namespace {

using namespace std::chrono_literals;

// `count` frames (a grid whose width is the frame number), then an optional
// failure, or (silent) waits for the stop signal like a producer that went quiet.
class CountingSource : public FrameSource {
 public:
  CountingSource(int count, const StopSignal* silent_after = nullptr, bool fail = false)
      : count_(count), silent_(silent_after), fail_(fail) {}
  Result<std::optional<Frame>> next() override {
    if (next_ < count_) {
      Frame f;
      f.mesh = test::grid(next_ + 1, 1);
      f.name = "frame " + std::to_string(next_);
      ++next_;
      produced.store(next_);
      return std::optional<Frame>(std::move(f));
    }
    if (fail_) return truncated("frame " + std::to_string(next_) + ": stream ended inside vertex data");
    if (silent_) {
      while (!silent_->requested()) std::this_thread::sleep_for(1ms);
      return StopSignal::cancelled("silent");
    }
    return std::optional<Frame>();
  }
  std::string describe() const override { return "counting"; }
  std::atomic<int> produced{0};

 private:
  int count_;
  int next_ = 0;
  const StopSignal* silent_;
  bool fail_;
};

std::vector<PumpedFrame> drain(FramePump& pump, std::chrono::milliseconds per_frame = 0ms) {
  std::vector<PumpedFrame> out;
  PumpedFrame f;
  while (pump.next(&f) == FramePump::Wait::kFrame) {
    out.push_back(std::move(f));
    if (per_frame.count()) std::this_thread::sleep_for(per_frame);
  }
  return out;
}

TEST(FramePump, BlockKeepsEveryFrameInOrderWithABoundedQueue) {
  StopSignal stop;
  FramePumpOptions o;
  o.queue_frames = 3;
  FramePump pump(std::make_unique<CountingSource>(40), o, stop);
  std::vector<PumpedFrame> got = drain(pump, 1ms);
  ASSERT_EQ(got.size(), 40u);
  for (size_t i = 0; i < got.size(); ++i) {
    EXPECT_EQ(got[i].sequence, i);
    EXPECT_EQ(got[i].frame.mesh.triangle_count(), 2 * (i + 1));
    if (i) {
      EXPECT_GE(got[i].arrival, got[i - 1].arrival);
    }
  }
  EXPECT_TRUE(pump.end_status().ok());
  EXPECT_EQ(pump.dropped(), 0u);
  EXPECT_LE(pump.most_queued(), 3u);
  EXPECT_EQ(pump.frames_read(), 40u);
}

TEST(FramePump, BlockHoldsTheReaderBackUntilTheConsumerTakes) {
  StopSignal stop;
  FramePumpOptions o;
  o.queue_frames = 2;
  auto source = std::make_unique<CountingSource>(100);
  CountingSource* raw = source.get();
  FramePump pump(std::move(source), o, stop);
  std::this_thread::sleep_for(100ms);
  // Two queued and one waiting to be queued: the rest is not even read.
  EXPECT_LE(raw->produced.load(), 3);
  EXPECT_EQ(drain(pump).size(), 100u);
}

TEST(FramePump, DropCountsWhatDidNotFit) {
  StopSignal stop;
  FramePumpOptions o;
  o.queue_frames = 2;
  o.overflow = OverflowPolicy::kDrop;
  std::atomic<uint64_t> last_reported{0};
  o.on_drop = [&](uint64_t n) { last_reported = n; };
  FramePump pump(std::make_unique<CountingSource>(200), o, stop);
  std::this_thread::sleep_for(50ms);  // the reader races ahead and fills the queue
  std::vector<PumpedFrame> got = drain(pump, 2ms);
  EXPECT_GT(pump.dropped(), 0u);
  EXPECT_EQ(got.size() + pump.dropped(), 200u);
  EXPECT_EQ(last_reported.load(), pump.dropped());
  for (size_t i = 1; i < got.size(); ++i) EXPECT_GT(got[i].sequence, got[i - 1].sequence);
  EXPECT_TRUE(pump.end_status().ok());
}

TEST(FramePump, FramesBeforeAnErrorComeFirst) {
  StopSignal stop;
  FramePump pump(std::make_unique<CountingSource>(3, nullptr, true), FramePumpOptions{}, stop);
  EXPECT_EQ(drain(pump).size(), 3u);
  EXPECT_EQ(pump.end_status().code(), ErrorCode::kTruncated);
  EXPECT_NE(pump.end_status().message().find("frame 3"), std::string::npos);
}

TEST(FramePump, DeadlinePassesWhileTheSourceIsQuietAndStopEndsIt) {
  StopSignal stop;
  FramePump pump(std::make_unique<CountingSource>(1, &stop), FramePumpOptions{}, stop);
  PumpedFrame f;
  EXPECT_EQ(pump.next(&f), FramePump::Wait::kFrame);
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_EQ(pump.next(&f, t0 + 50ms), FramePump::Wait::kTimeout);
  EXPECT_GE(std::chrono::steady_clock::now() - t0, 50ms);
  stop.request();
  EXPECT_EQ(pump.next(&f), FramePump::Wait::kEnd);
  EXPECT_EQ(pump.end_status().code(), ErrorCode::kCancelled);
}

TEST(FramePump, DestroyedEarlyItStopsTheReader) {
  StopSignal stop;
  {
    FramePumpOptions o;
    o.queue_frames = 1;
    FramePump pump(std::make_unique<CountingSource>(5, &stop), o, stop);
    std::this_thread::sleep_for(20ms);  // the reader waits for room
  }
  {
    StopSignal quiet;
    FramePump pump(std::make_unique<CountingSource>(0, &quiet), FramePumpOptions{}, quiet);
    std::this_thread::sleep_for(20ms);  // the reader waits for bytes that never come
  }
  SUCCEED();  // both joined
}

}  // namespace
}  // namespace ultron
