// UltWriter: what it accepts, what it refuses, and that it only appends.
#include <gtest/gtest.h>
#include <unistd.h>

#include <thread>

#include "ult_test_util.h"

namespace ultron {
namespace {

std::unique_ptr<UltWriter> writer(MemoryByteSink& sink) {
  auto w = UltWriter::create(sink, test::test_header());
  EXPECT_TRUE(w.ok()) << w.status().message();
  return std::move(w).value();
}

TEST(UltWriter, HeaderIsWrittenAndFlushedAtCreate) {
  MemoryByteSink sink;
  auto w = writer(sink);
  EXPECT_EQ(sink.bytes.size(), 8u + 16 + 32 + 3);
  EXPECT_EQ(w->bytes_written(), sink.bytes.size());
  EXPECT_TRUE(w->index().empty());
}

TEST(UltWriter, IndexRecordsWhereEachSegmentWent) {
  MemoryByteSink sink;
  auto w = writer(sink);
  uint64_t frame = 0;
  for (uint64_t n = 0; n < 3; ++n) {
    const uint64_t before = sink.bytes.size();
    const SegmentPacket p = test::test_segment(n, frame, static_cast<uint32_t>(n + 1), 10 * n);
    ASSERT_TRUE(w->write_segment(p).ok());
    ASSERT_EQ(w->index().size(), n + 1);
    const IndexEntry& e = w->index().back();
    EXPECT_EQ(e.offset, before);
    EXPECT_EQ(e.size, sink.bytes.size() - before);
    EXPECT_EQ(e.number, n);
    EXPECT_EQ(e.first_frame, frame);
    EXPECT_EQ(e.frame_count, n + 1);
    EXPECT_EQ(e.first_timestamp, p.info.timestamps.front());
    frame += n + 1;
  }
  const uint64_t before_close = sink.bytes.size();
  ASSERT_TRUE(w->close().ok());
  EXPECT_EQ(sink.bytes.size(), before_close + 16 + 8 + 3 * 44 + 32);
  EXPECT_FALSE(w->write_segment(test::test_segment(3, frame, 1, 1)).ok());
  EXPECT_FALSE(w->write_metadata("{}").ok());
  EXPECT_FALSE(w->close().ok());
}

TEST(UltWriter, RefusesSegmentsThatDoNotFollowOn) {
  MemoryByteSink sink;
  auto w = writer(sink);
  ASSERT_TRUE(w->write_segment(test::test_segment(4, 10, 3, 5)).ok());  // any first number and frame
  const size_t size = sink.bytes.size();
  auto refused = [&](SegmentPacket p, const std::string& why) {
    Status s = w->write_segment(p);
    EXPECT_EQ(s.code(), ErrorCode::kInvalidArgument) << why;
    EXPECT_NE(s.message().find(why), std::string::npos) << s.message();
  };
  refused(test::test_segment(6, 13, 1, 5), "segment 6 follows segment 4");
  refused(test::test_segment(4, 13, 1, 5), "segment 4 follows segment 4");
  refused(test::test_segment(5, 12, 1, 5), "segment 5 starts at frame 12, segment 4 ends before frame 13");
  SegmentPacket back_in_time = test::test_segment(5, 13, 2, 5);
  back_in_time.info.timestamps = {100, 200};
  refused(back_in_time, "segment 5 starts at time 100");
  SegmentPacket inner = test::test_segment(5, 13, 3, 5);
  inner.info.timestamps = {50000, 50001, 50000};
  refused(inner, "segment 5: timestamp of frame 2 goes back in time");
  SegmentPacket empty = test::test_segment(5, 13, 1, 5);
  empty.info.timestamps.clear();
  refused(empty, "segment 5 has no frames");
  // Equal timestamps are allowed (non-decreasing), also across segments.
  SegmentPacket same = test::test_segment(5, 13, 2, 5);
  const int64_t last = test::test_segment(4, 10, 3, 5).info.timestamps.back();
  same.info.timestamps = {last, last};
  EXPECT_EQ(sink.bytes.size(), size) << "a refused segment must not write anything";
  EXPECT_TRUE(w->write_segment(same).ok());
}

TEST(UltWriter, RefusesBadHeadersAndMetadata) {
  MemoryByteSink sink;
  StreamHeader h = test::test_header();
  h.timebase_den = 0;
  EXPECT_EQ(UltWriter::create(sink, h).status().code(), ErrorCode::kInvalidArgument);
  h = test::test_header();
  h.attributes = 1u << 7;
  EXPECT_EQ(UltWriter::create(sink, h).status().code(), ErrorCode::kInvalidArgument);
  h = test::test_header();
  h.codec_config.resize(ContainerLimits{}.max_codec_config + 1);
  EXPECT_EQ(UltWriter::create(sink, h).status().code(), ErrorCode::kInvalidArgument);
  EXPECT_TRUE(sink.bytes.empty());
  auto w = writer(sink);
  EXPECT_FALSE(w->write_metadata(std::string("{\"bad\":\"\xc3\x28\"}")).ok());
  EXPECT_FALSE(w->write_metadata(std::string("\xed\xa0\x80")).ok());  // a surrogate
  EXPECT_FALSE(w->write_metadata(std::string("\xc0\xaf")).ok());      // overlong
  EXPECT_FALSE(w->write_metadata(std::string("caf\xc3")).ok());       // cut short
  EXPECT_TRUE(w->write_metadata("{\"name\":\"caf\xc3\xa9 \xf0\x9f\x8e\xa5\"}").ok());
}

// A sink that fails after `budget` bytes, like a full disk or a closed socket.
class FailingSink : public ByteSink {
 public:
  explicit FailingSink(size_t budget) : budget_(budget) {}
  Status write(const uint8_t*, size_t size) override {
    if (size > budget_) return io_error("disk full");
    budget_ -= size;
    return ok_status();
  }
  Status flush() override { return ok_status(); }

 private:
  size_t budget_;
};

TEST(UltWriter, ASinkErrorIsStickyBecauseTheBytesAfterItAreUnknown) {
  FailingSink sink(200);
  auto w = UltWriter::create(sink, test::test_header());
  ASSERT_TRUE(w.ok());
  Status first = (*w)->write_segment(test::test_segment(0, 0, 2, 500));
  EXPECT_EQ(first.code(), ErrorCode::kIoError);
  EXPECT_EQ((*w)->write_segment(test::test_segment(0, 0, 1, 1)).message(), first.message());
  EXPECT_FALSE((*w)->close().ok());
}

// The writer never seeks: a pipe works, and the other end sees every segment
// as soon as write_segment returns.
TEST(UltWriter, WritesToAPipeThatADemuxerReads) {
  int fds[2];
  ASSERT_EQ(::pipe(fds), 0);
  std::vector<uint8_t> received;
  std::thread reader([&] {
    uint8_t buf[4096];
    for (ssize_t n; (n = ::read(fds[0], buf, sizeof buf)) > 0;) received.insert(received.end(), buf, buf + n);
    ::close(fds[0]);
  });
  {
    FdByteSink sink(fds[1], "pipe", true);
    auto w = UltWriter::create(sink, test::test_header());
    ASSERT_TRUE(w.ok());
    uint64_t frame = 0;
    for (uint64_t n = 0; n < 20; ++n, frame += 3)
      ASSERT_TRUE((*w)->write_segment(test::test_segment(n, frame, 3, 3000)).ok());
    ASSERT_TRUE((*w)->close().ok());
  }
  reader.join();
  const auto events = test::demux_events(received, {4096});
  EXPECT_EQ(events.size(), 1 + 20 + 2 + 1u);
  EXPECT_EQ(events.back(), "status ok ");
  auto r = UltReader::open_bytes(received, {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE((*r)->has_footer());
  EXPECT_EQ((*r)->segments().size(), 20u);
}

TEST(UltWriter, CreateFileSinkReportsTheReason) {
  auto s = create_file_sink("/nonexistent-dir/x.ult");
  ASSERT_FALSE(s.ok());
  EXPECT_EQ(s.status().code(), ErrorCode::kIoError);
  EXPECT_NE(s.status().message().find("cannot create /nonexistent-dir/x.ult (No such file or directory)"),
            std::string::npos)
      << s.status().message();
}

}  // namespace
}  // namespace ultron
