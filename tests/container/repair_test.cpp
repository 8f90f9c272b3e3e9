// repair_file: a crashed writer's file gets its index and footer back with no
// complete segment lost; files it cannot fix are left alone.
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <random>
#include <thread>

#include "ult_test_util.h"

namespace ultron {
namespace {

using test::make_file;
using test::TestFile;

std::unique_ptr<UltReader> verified(const std::string& path) {
  auto r = UltReader::open_file(path, {}, OpenMode::kVerify);
  EXPECT_TRUE(r.ok()) << r.status().message();
  return r.ok() ? std::move(r).value() : nullptr;
}

TEST(Repair, EveryTruncationIsRepairedWithTheCompleteSegments) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("torn.ult");
  const uint64_t shdr_end = 8 + 16 + 32 + 3;
  for (size_t cut = shdr_end; cut <= f.bytes.size(); ++cut) {
    test::write_file(path, test::slice(f.bytes, 0, cut));
    auto outcome = repair_file(path);
    ASSERT_TRUE(outcome.ok()) << cut << ": " << outcome.status().message();
    std::vector<IndexEntry> complete;
    for (const IndexEntry& e : f.index)
      if (e.offset + e.size <= cut) complete.push_back(e);
    EXPECT_EQ(outcome->segments, complete.size()) << cut;
    EXPECT_EQ(outcome->changed, cut != f.bytes.size()) << cut;
    auto r = verified(path);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->has_footer()) << cut;
    EXPECT_TRUE(r->problems().empty()) << cut << ": " << r->problems()[0].message;
    EXPECT_EQ(r->segments(), complete) << cut;
    for (size_t i = 0; i < complete.size(); ++i) {
      auto p = r->read_segment(i);
      ASSERT_TRUE(p.ok());
      EXPECT_EQ(p->payload, f.segments[i].payload);
    }
    // Metadata before the first segment survives whenever it was complete.
    EXPECT_EQ(r->metadata().size(), cut >= f.index[0].offset ? 2u : cut >= shdr_end + 16 + 33 ? 1u : 0u) << cut;
  }
  std::remove(path.c_str());
}

TEST(Repair, LeavesAValidFileAlone) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("valid.ult");
  test::write_file(path, f.bytes);
  auto outcome = repair_file(path);
  ASSERT_TRUE(outcome.ok());
  EXPECT_FALSE(outcome->changed);
  EXPECT_EQ(outcome->segments, 4u);
  EXPECT_EQ(test::read_file(path), f.bytes);
  std::remove(path.c_str());
}

TEST(Repair, RefusesDamageItCannotFixAndTouchesNothing) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("damaged.ult");
  std::vector<uint8_t> b = test::slice(f.bytes, 0, f.data_end);  // no footer
  b[f.index[1].offset + 30] ^= 0x08;
  test::write_file(path, b);
  auto outcome = repair_file(path);
  ASSERT_FALSE(outcome.ok());
  EXPECT_EQ(outcome.status().code(), ErrorCode::kCorrupt);
  EXPECT_NE(
      outcome.status().message().find("segment 1 at byte " + std::to_string(f.index[1].offset) + ": checksum mismatch"),
      std::string::npos)
      << outcome.status().message();
  EXPECT_EQ(test::read_file(path), b);
  test::write_file(path, {'n', 'o', 'p', 'e'});
  EXPECT_FALSE(repair_file(path).ok());
  EXPECT_EQ(test::read_file(path).size(), 4u);
  std::remove(path.c_str());
}

// A later stream is data, not a torn tail (QA: `cat a.ult b.ult` repaired
// to a.ult's frames alone, exit 0): whether the first stream was closed
// or torn, repair refuses and leaves every byte as it was.
TEST(Repair, RefusesConcatenatedStreamsAndTouchesNothing) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("chained.ult");
  for (const uint64_t first_end : {uint64_t(f.bytes.size()), f.data_end, f.index[2].offset + 5}) {
    std::vector<uint8_t> b = test::slice(f.bytes, 0, first_end);
    b.insert(b.end(), f.bytes.begin(), f.bytes.end());
    test::write_file(path, b);
    auto outcome = repair_file(path);
    ASSERT_FALSE(outcome.ok()) << first_end;
    EXPECT_NE(outcome.status().message().find("another stream begins at byte " + std::to_string(first_end)),
              std::string::npos)
        << outcome.status().message();
    EXPECT_EQ(test::read_file(path), b) << first_end;
  }
  std::remove(path.c_str());
}

TEST(Repair, ReplacesABadIndexOrFooter) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("badindex.ult");
  for (uint64_t flip : {f.data_end + 20, f.bytes.size() - 10, f.bytes.size() - 1}) {
    std::vector<uint8_t> b = f.bytes;
    b[flip] ^= 0x01;
    test::write_file(path, b);
    auto outcome = repair_file(path);
    ASSERT_TRUE(outcome.ok()) << outcome.status().message();
    EXPECT_TRUE(outcome->changed);
    EXPECT_EQ(outcome->kept_bytes, f.data_end);
    EXPECT_EQ(test::read_file(path), f.bytes) << "the index written again is the one the writer wrote";
  }
  std::remove(path.c_str());
}

// Passes bytes on until `limit`, then dies in the middle of a write, the way
// a writer killed by the OOM killer or a power cut leaves a file.
class DyingSink : public ByteSink {
 public:
  DyingSink(ByteSink& inner, uint64_t limit) : inner_(inner), limit_(limit) {}
  Status write(const uint8_t* data, size_t size) override {
    if (written_ + size > limit_) {
      (void)inner_.write(data, static_cast<size_t>(limit_ - written_));
      ::raise(SIGKILL);
    }
    written_ += size;
    return inner_.write(data, size);
  }
  Status flush() override { return inner_.flush(); }

 private:
  ByteSink& inner_;
  uint64_t limit_;
  uint64_t written_ = 0;
};

// Runs `write` in a child process, waits for it to end, and returns how it ended.
template <typename Write>
int in_child(Write write) {
  const pid_t pid = ::fork();
  if (pid == 0) {
    write();
    ::_exit(0);
  }
  int status = 0;
  ::waitpid(pid, &status, 0);
  return status;
}

TEST(Repair, AWriterKilledInsideAWriteLosesOnlyTheSegmentItWasWriting) {
  const TestFile f = make_file();
  const std::string path = test::temp_path("dying.ult");
  for (uint64_t limit = f.index[0].offset + 1; limit < f.data_end; limit += 7) {
    const int status = in_child([&] {
      auto file = create_file_sink(path);
      DyingSink sink(**file, limit);
      auto w = UltWriter::create(sink, test::test_header());
      for (const std::string& m : test::FileSpec{}.metadata) (void)(*w)->write_metadata(m);
      for (const SegmentPacket& p : f.segments) (void)(*w)->write_segment(p);
    });
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL) << limit;
    ASSERT_EQ(test::read_file(path), test::slice(f.bytes, 0, limit));
    auto outcome = repair_file(path);
    ASSERT_TRUE(outcome.ok()) << outcome.status().message();
    size_t complete = 0;
    for (const IndexEntry& e : f.index) complete += e.offset + e.size <= limit;
    EXPECT_EQ(outcome->segments, complete) << limit;
    auto r = verified(path);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->has_footer() && r->problems().empty()) << limit;
  }
  std::remove(path.c_str());
}

// A writer process killed with SIGKILL at a random moment: every segment it
// had finished writing is still there after the repair.
TEST(Repair, AKilledWriterLosesNoCompleteSegment) {
  const std::string path = test::temp_path("killed.ult");
  std::mt19937 rng(42);
  int mid_chunk = 0;
  for (int trial = 0; trial < 12; ++trial) {
    int fds[2];
    ASSERT_EQ(::pipe(fds), 0);
    const pid_t pid = ::fork();
    ASSERT_GE(pid, 0);
    if (pid == 0) {
      ::close(fds[0]);
      auto sink = create_file_sink(path);
      if (!sink.ok()) ::_exit(2);
      auto w = UltWriter::create(**sink, test::test_header());
      if (!w.ok()) ::_exit(3);
      uint64_t done = ~uint64_t{0};  // "header written"
      if (::write(fds[1], &done, 8) != 8) ::_exit(4);
      for (uint64_t n = 0; n < 5000; ++n) {
        if (!(*w)->write_segment(test::test_segment(n, 2 * n, 2, 8000 + 997 * (n % 5))).ok()) ::_exit(5);
        if (::write(fds[1], &n, 8) != 8) ::_exit(6);
      }
      ::_exit(0);  // never closed: as good as a crash
    }
    ::close(fds[1]);
    uint64_t first = 0;
    ASSERT_EQ(::read(fds[0], &first, 8), 8);
    std::this_thread::sleep_for(std::chrono::microseconds(rng() % 8000));
    ::kill(pid, SIGKILL);
    int status = 0;
    ::waitpid(pid, &status, 0);
    uint64_t reported = 0;
    for (uint64_t n; ::read(fds[0], &n, 8) == 8;) reported = n + 1;
    ::close(fds[0]);

    const uint64_t size_before = test::read_file(path).size();
    auto outcome = repair_file(path);
    ASSERT_TRUE(outcome.ok()) << outcome.status().message();
    EXPECT_GE(outcome->segments, reported) << "trial " << trial;
    mid_chunk += outcome->dropped_bytes > 0;
    EXPECT_EQ(outcome->kept_bytes + outcome->dropped_bytes, size_before);
    auto r = verified(path);
    ASSERT_TRUE(r);
    EXPECT_TRUE(r->has_footer());
    EXPECT_TRUE(r->problems().empty()) << r->problems()[0].message;
    ASSERT_EQ(r->segments().size(), outcome->segments);
    for (size_t i = 0; i < r->segments().size(); ++i) {
      auto p = r->read_segment(i);
      ASSERT_TRUE(p.ok()) << p.status().message();
      EXPECT_EQ(p->info.number, i);
      EXPECT_EQ(p->payload, test::test_payload(i, 8000 + 997 * (i % 5)));
    }
  }
  // Not a guarantee of the test's worth, but a hint if the timing stops reaching mid-chunk kills.
  RecordProperty("kills_mid_chunk", mid_chunk);
  std::remove(path.c_str());
}

}  // namespace
}  // namespace ultron
