// Splice planning and the splice body: the bytes a splice response sends are
// those of splice_segments(), for every span, and a live splice follows a
// growing file.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include "body_source.h"
#include "chunk_check.h"
#include "container/ult_test_util.h"
#include "splice_plan.h"

namespace ultron::server {
namespace {

std::vector<IndexEntry> entries(std::initializer_list<uint64_t> numbers) {
  std::vector<IndexEntry> out;
  uint64_t offset = 100, frame = 0;
  for (uint64_t n : numbers) {
    IndexEntry e;
    e.number = n;
    e.offset = offset;
    e.size = 60;
    e.first_frame = frame;
    e.frame_count = 2;
    out.push_back(e);
    offset += 60;
    frame += 2;
  }
  return out;
}

SegmentSelection from(uint64_t first) { return SegmentSelection{first, std::nullopt, false}; }
SegmentSelection span(uint64_t a, uint64_t b) { return SegmentSelection{a, b, false}; }
SegmentSelection latest() { return SegmentSelection{0, std::nullopt, true}; }

TEST(SplicePlan, ResolveInAClosedFile) {
  const auto s = entries({3, 4, 5, 6});
  EXPECT_EQ(resolve_selection(s, from(4), false)->first, 4u);
  EXPECT_EQ(resolve_selection(s, latest(), false)->first, 6u);
  EXPECT_EQ(*resolve_selection(s, span(3, 6), false)->last, 6u);
  for (const SegmentSelection& bad : {from(2), from(7), span(5, 7), span(0, 3)}) {
    Result<SegmentSpan> r = resolve_selection(s, bad, false);
    ASSERT_FALSE(r.ok());
    EXPECT_NE(r.status().message().find("the file has segments 3:6"), std::string::npos) << r.status().message();
  }
  EXPECT_FALSE(resolve_selection({}, latest(), false).ok());
  EXPECT_FALSE(resolve_selection({}, from(0), false).ok());
}

TEST(SplicePlan, ResolveInALiveFileWaitsForWhatIsToCome) {
  const auto s = entries({0, 1, 2});
  EXPECT_EQ(resolve_selection(s, from(9), true)->first, 9u);
  EXPECT_EQ(*resolve_selection(s, span(1, 9), true)->last, 9u);
  EXPECT_EQ(resolve_selection(s, latest(), true)->first, 2u);
  EXPECT_EQ(resolve_selection({}, latest(), true)->first, 0u);
  EXPECT_FALSE(resolve_selection(entries({5, 6}), from(2), true).ok());  // gone already
}

TEST(SplicePlan, Positions) {
  const auto s = entries({3, 4, 5, 6});
  Positions p = positions_of(s, SegmentSpan{4, 5});
  EXPECT_EQ(p.first, 1u);
  EXPECT_EQ(p.end, 3u);
  p = positions_of(s, SegmentSpan{5, std::nullopt});
  EXPECT_EQ(p.first, 2u);
  EXPECT_EQ(p.end, 4u);
  p = positions_of(s, SegmentSpan{9, std::nullopt});
  EXPECT_EQ(p.first, p.end);
}

TEST(SplicePlan, BuilderRefusesAGap) {
  SpliceBuilder b(62);
  auto s = entries({0, 1, 2});
  ASSERT_TRUE(b.add(s[0]).ok());
  EXPECT_EQ(b.add(s[0]).status().code(), ErrorCode::kCorrupt);
  EXPECT_EQ(b.add(s[2]).status().code(), ErrorCode::kCorrupt);
  Result<IndexEntry> e = b.add(s[1]);
  ASSERT_TRUE(e.ok());
  EXPECT_EQ(e->offset, 62u + 60u);
  EXPECT_EQ(b.size(), 62u + 120u);
  EXPECT_EQ(b.total_size(), b.size() + b.tail().size());
}

class SpliceBodyTest : public ::testing::Test {
 protected:
  void SetUp() override {
    test::FileSpec spec;
    spec.segments = 6;
    file_ = test::make_file(spec);
    path_ = test::temp_path("server_splice.ult");
    test::write_file(path_, file_.bytes);
  }
  void TearDown() override { ::unlink(path_.c_str()); }
  std::shared_ptr<ServedFile> served() {
    struct stat st;
    ::stat(path_.c_str(), &st);
    CatalogueEntry e{"s.ult", path_, {static_cast<uint64_t>(st.st_dev), static_cast<uint64_t>(st.st_ino), 0, 0}};
    return std::make_shared<ServedFile>(e);
  }
  // Every byte of a body, pieces resolved against the file; each verified chunk checked.
  std::vector<uint8_t> drain(BodySource& body, const std::vector<uint8_t>& bytes, BodySource::Pull* last) {
    std::vector<uint8_t> out;
    std::deque<BodyPiece> q;
    std::string why;
    while ((*last = body.pull(q, &why)) == BodySource::Pull::kPieces) {
      for (const BodyPiece& p : q) {
        if (p.length == 0) {
          out.insert(out.end(), p.bytes.begin(), p.bytes.end());
          continue;
        }
        const std::vector<uint8_t> chunk = test::slice(bytes, p.offset, p.length);
        if (p.verify) {
          ChunkCheck check(p.length, make_fourcc('S', 'E', 'G', 'M'));
          EXPECT_TRUE(check.update(chunk.data(), chunk.size()).ok());
        }
        out.insert(out.end(), chunk.begin(), chunk.end());
      }
      q.clear();
    }
    return out;
  }
  test::TestFile file_;
  std::string path_;
};

TEST_F(SpliceBodyTest, ClosedFileGivesTheBytesOfSpliceSegments) {
  auto reader = UltReader::open_bytes(file_.bytes);
  ASSERT_TRUE(reader.ok());
  bool stopping = false;
  for (size_t first = 0; first < 6; ++first) {
    for (size_t last = first; last < 6; ++last) {
      auto f = served();
      auto body = splice_body(f, *(*reader)->read_prefix(), SegmentSpan{first, last}, LiveContext{10, &stopping});
      BodySource::Pull end;
      const std::vector<uint8_t> got = drain(*body, file_.bytes, &end);
      EXPECT_EQ(end, BodySource::Pull::kEnd);
      EXPECT_EQ(got, *splice_segments(**reader, first, last)) << first << ":" << last;
      // The length announced up front is the length sent.
      SpliceBuilder b((*reader)->read_prefix()->size());
      for (size_t i = first; i <= last; ++i) ASSERT_TRUE(b.add((*reader)->segments()[i]).ok());
      EXPECT_EQ(b.total_size(), got.size());
    }
  }
}

TEST_F(SpliceBodyTest, LiveFileGrowsUnderTheBody) {
  // The file as a writer leaves it mid-stream: three segments and half of the fourth.
  const std::vector<uint8_t> part(file_.bytes.begin(), file_.bytes.begin() + file_.index[3].offset + 20);
  test::write_file(path_, part);
  bool stopping = false;
  auto f = served();
  ASSERT_TRUE(f->is_live(60));
  auto prefix = (*f->container())->read_prefix();
  auto body = splice_body(f, *prefix, SegmentSpan{1, std::nullopt}, LiveContext{60, &stopping});
  auto raw = live_file_body(f, 0, LiveContext{60, &stopping});
  BodySource::Pull end;
  std::vector<uint8_t> got = drain(*body, part, &end);
  EXPECT_EQ(end, BodySource::Pull::kWait);
  std::vector<uint8_t> got_raw = drain(*raw, part, &end);
  EXPECT_EQ(end, BodySource::Pull::kWait);
  EXPECT_EQ(got_raw, test::slice(part, 0, file_.index[3].offset));  // whole chunks only
  // The writer finishes the file (index and footer included).
  test::write_file(path_, file_.bytes);
  std::vector<uint8_t> more = drain(*body, file_.bytes, &end);
  EXPECT_EQ(end, BodySource::Pull::kEnd);
  got.insert(got.end(), more.begin(), more.end());
  auto reader = UltReader::open_bytes(file_.bytes);
  EXPECT_EQ(got, *splice_segments(**reader, 1, 5));
  more = drain(*raw, file_.bytes, &end);
  EXPECT_EQ(end, BodySource::Pull::kEnd);
  got_raw.insert(got_raw.end(), more.begin(), more.end());
  EXPECT_EQ(got_raw, file_.bytes);  // the file, byte for byte
}

TEST_F(SpliceBodyTest, StoppingEndsALiveBodyWithWhatWasSent) {
  const std::vector<uint8_t> part(file_.bytes.begin(), file_.bytes.begin() + file_.index[3].offset);
  test::write_file(path_, part);
  bool stopping = false;
  auto f = served();
  auto body = splice_body(f, *(*f->container())->read_prefix(), SegmentSpan{0, std::nullopt}, LiveContext{60, &stopping});
  BodySource::Pull end;
  std::vector<uint8_t> got = drain(*body, part, &end);
  EXPECT_EQ(end, BodySource::Pull::kWait);
  stopping = true;
  const std::vector<uint8_t> tail = drain(*body, part, &end);
  EXPECT_EQ(end, BodySource::Pull::kEnd);
  got.insert(got.end(), tail.begin(), tail.end());
  // A closed file of the three segments sent.
  auto r = UltReader::open_bytes(got, {}, OpenMode::kVerify);
  ASSERT_TRUE(r.ok());
  EXPECT_TRUE((*r)->has_footer());
  EXPECT_EQ((*r)->segments().size(), 3u);
  EXPECT_TRUE((*r)->problems().empty());
}

TEST_F(SpliceBodyTest, AShrunkFileFailsTheBody) {
  bool stopping = false;
  auto f = served();
  auto raw = live_file_body(f, 0, LiveContext{60, &stopping});
  BodySource::Pull end;
  drain(*raw, file_.bytes, &end);
  test::write_file(path_, test::slice(file_.bytes, 0, 100));
  drain(*raw, file_.bytes, &end);
  EXPECT_EQ(end, BodySource::Pull::kFail);
}

TEST(ChunkCheck, AnySplitVerifiesAndDamageIsCaughtByTheLastPiece) {
  const test::TestFile f = test::make_file();
  const IndexEntry& e = f.index[2];
  std::vector<uint8_t> chunk = test::slice(f.bytes, e.offset, e.size);
  const uint32_t segm = make_fourcc('S', 'E', 'G', 'M');
  for (size_t step : {size_t{1}, size_t{3}, size_t{8}, size_t{13}, chunk.size()}) {
    ChunkCheck c(chunk.size(), segm);
    for (size_t at = 0; at < chunk.size(); at += step)
      ASSERT_TRUE(c.update(chunk.data() + at, std::min(step, chunk.size() - at)).ok()) << step << " " << at;
    EXPECT_TRUE(c.complete());
  }
  for (size_t flip : {size_t{9}, chunk.size() / 2, chunk.size() - 1}) {
    std::vector<uint8_t> bad = chunk;
    bad[flip] ^= 0x10;
    ChunkCheck c(bad.size(), segm);
    ASSERT_TRUE(c.update(bad.data(), bad.size() - 1).ok());
    EXPECT_EQ(c.update(bad.data() + bad.size() - 1, 1).code(), ErrorCode::kCorrupt) << flip;
  }
  ChunkCheck wrong_type(chunk.size(), make_fourcc('m', 'e', 't', 'a'));
  EXPECT_FALSE(wrong_type.update(chunk.data(), 8).ok());
  ChunkCheck wrong_size(chunk.size() + 1, segm);
  EXPECT_FALSE(wrong_size.update(chunk.data(), 8).ok());
  ChunkCheck too_much(chunk.size(), segm);
  std::vector<uint8_t> longer = chunk;
  longer.push_back(0);
  EXPECT_FALSE(too_much.update(longer.data(), longer.size()).ok());
}

TEST(RemoteIndex, FooterAndIndexFromTheirBytes) {
  const test::TestFile f = test::make_file();
  const std::vector<uint8_t> foot = test::slice(f.bytes, f.bytes.size() - kUltFooterSize, kUltFooterSize);
  Result<uint64_t> at = parse_footer(foot.data(), foot.size());
  ASSERT_TRUE(at.ok()) << at.status().message();
  EXPECT_EQ(*at, f.data_end);
  const std::vector<uint8_t> index = test::slice(f.bytes, *at, f.bytes.size() - kUltFooterSize - *at);
  Result<std::vector<IndexEntry>> entries = parse_index_chunk(index.data(), index.size(), *at);
  ASSERT_TRUE(entries.ok()) << entries.status().message();
  EXPECT_EQ(*entries, f.index);
  // And what a splicer appends is what the writer wrote.
  EXPECT_EQ(index_and_footer(f.index, f.data_end), test::slice(f.bytes, f.data_end, f.bytes.size() - f.data_end));
  EXPECT_EQ(index_and_footer_size(f.index.size()), f.bytes.size() - f.data_end);
}

TEST(RemoteIndex, DamageAndLiveFilesAreRefused) {
  const test::TestFile f = test::make_file();
  std::vector<uint8_t> foot = test::slice(f.bytes, f.bytes.size() - kUltFooterSize, kUltFooterSize);
  EXPECT_FALSE(parse_footer(foot.data(), 31).ok());
  foot[20] ^= 1;
  EXPECT_EQ(parse_footer(foot.data(), foot.size()).status().code(), ErrorCode::kCorrupt);
  const std::vector<uint8_t> not_foot = test::slice(f.bytes, f.index[1].offset, kUltFooterSize);
  EXPECT_EQ(parse_footer(not_foot.data(), not_foot.size()).status().code(), ErrorCode::kCorrupt);
  std::vector<uint8_t> index = test::slice(f.bytes, f.data_end, f.bytes.size() - kUltFooterSize - f.data_end);
  EXPECT_FALSE(parse_index_chunk(index.data(), index.size(), 10).ok());  // entries past where it claims to be
  EXPECT_FALSE(parse_index_chunk(index.data(), index.size() - 1, f.data_end).ok());
  index[30] ^= 1;
  EXPECT_FALSE(parse_index_chunk(index.data(), index.size(), f.data_end).ok());
}

}  // namespace
}  // namespace ultron::server
