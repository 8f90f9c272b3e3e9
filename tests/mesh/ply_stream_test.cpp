// Concatenated PLY files are a frame stream: the reader must give the same
// frames whatever the chunking of the bytes, and must not need bytes of the
// next frame to finish the current one.
#include <gtest/gtest.h>

#include "mesh/test_meshes.h"
#include "ultron/ply.h"

namespace ultron {
namespace {

std::vector<uint8_t> three_frame_stream() {
  std::vector<uint8_t> all;
  Mesh a = test::cube_with_attributes();
  Mesh b = test::grid(3, 2);
  Mesh c = test::cube();
  PlyWriteOptions ascii;
  ascii.format = PlyFormat::kAscii;
  ascii.time_seconds = 0.5;
  for (const auto& part : {write_ply(a), write_ply(b, ascii), write_ply(c)}) all.insert(all.end(), part.begin(), part.end());
  return all;
}

std::vector<Frame> read_all(ByteSource& src) {
  PlyStreamReader reader(src);
  std::vector<Frame> frames;
  for (;;) {
    auto f = reader.next();
    EXPECT_TRUE(f.ok()) << f.status().message();
    if (!f.ok() || !*f) break;
    frames.push_back(std::move(**f));
  }
  return frames;
}

TEST(PlyStream, ReadsConcatenatedFrames) {
  std::vector<uint8_t> bytes = three_frame_stream();
  MemoryByteSource src(bytes.data(), bytes.size(), "stream");
  std::vector<Frame> frames = read_all(src);
  ASSERT_EQ(frames.size(), 3u);
  EXPECT_EQ(frames[0].mesh.vertex_count(), 8u);
  EXPECT_EQ(frames[1].mesh.vertex_count(), 12u);
  EXPECT_EQ(frames[1].time_seconds.value_or(-1), 0.5);
  EXPECT_FALSE(frames[2].time_seconds.has_value());
  EXPECT_EQ(frames[2].mesh.triangles, test::cube().triangles);
}

TEST(PlyStream, EveryChunkSizeGivesTheSameFrames) {
  std::vector<uint8_t> bytes = three_frame_stream();
  MemoryByteSource whole(bytes.data(), bytes.size(), "stream");
  std::vector<Frame> expected = read_all(whole);
  for (size_t chunk : {size_t(1), size_t(2), size_t(3), size_t(7), size_t(64), size_t(1000)}) {
    MemoryByteSource src(bytes.data(), bytes.size(), "stream", chunk);
    std::vector<Frame> got = read_all(src);
    ASSERT_EQ(got.size(), expected.size()) << "chunk " << chunk;
    for (size_t i = 0; i < got.size(); ++i) {
      EXPECT_EQ(got[i].mesh.positions, expected[i].mesh.positions) << "chunk " << chunk;
      EXPECT_EQ(got[i].mesh.triangles, expected[i].mesh.triangles) << "chunk " << chunk;
      EXPECT_EQ(got[i].mesh.colors, expected[i].mesh.colors) << "chunk " << chunk;
    }
  }
}

// Splitting the stream in two at every byte: the first half ends in a clean
// end-of-stream or a truncation error, never a wrong frame; the reader never
// asks for bytes beyond the frame it is reading.
class StopAtSource : public ByteSource {
 public:
  StopAtSource(const std::vector<uint8_t>& data, size_t stop) : data_(data), stop_(stop) {}
  Result<size_t> read(uint8_t* dst, size_t capacity) override {
    size_t n = std::min(capacity, stop_ - pos_);
    std::copy(data_.begin() + static_cast<long>(pos_), data_.begin() + static_cast<long>(pos_ + n), dst);
    pos_ += n;
    return n;
  }
  std::string name() const override { return "cut"; }

 private:
  const std::vector<uint8_t>& data_;
  size_t stop_;
  size_t pos_ = 0;
};

TEST(PlyStream, FrameIsCompleteAtItsLastByte) {
  Mesh a = test::cube();
  std::vector<uint8_t> first = write_ply(a);
  std::vector<uint8_t> bytes = first;
  std::vector<uint8_t> second = write_ply(test::grid(2, 2));
  bytes.insert(bytes.end(), second.begin(), second.end());
  for (size_t cut = 0; cut <= bytes.size(); ++cut) {
    StopAtSource src(bytes, cut);
    PlyStreamReader reader(src);
    size_t complete = 0;
    for (;;) {
      auto f = reader.next();
      if (!f.ok()) {
        EXPECT_EQ(f.status().code(), ErrorCode::kTruncated) << "cut " << cut << ": " << f.status().message();
        break;
      }
      if (!*f) break;
      ++complete;
    }
    const size_t expect = cut >= bytes.size() ? 2 : cut >= first.size() ? 1 : 0;
    EXPECT_EQ(complete, expect) << "cut at byte " << cut;
  }
}

TEST(PlyStream, EmptyStreamIsACleanEnd) {
  MemoryByteSource src(nullptr, 0, "empty");
  PlyStreamReader reader(src);
  auto f = reader.next();
  ASSERT_TRUE(f.ok());
  EXPECT_FALSE(f->has_value());
}

TEST(PlyStream, GarbageBetweenFramesIsAnErrorNamingTheOffset) {
  std::vector<uint8_t> bytes = write_ply(test::cube());
  const size_t end_of_first = bytes.size();
  for (char c : std::string("garbage\n")) bytes.push_back(static_cast<uint8_t>(c));
  MemoryByteSource src(bytes.data(), bytes.size(), "stdin");
  PlyStreamReader reader(src);
  ASSERT_TRUE(reader.next().ok());
  auto f = reader.next();
  ASSERT_FALSE(f.ok());
  EXPECT_EQ(f.status().code(), ErrorCode::kCorrupt);
  EXPECT_NE(f.status().message().find("stdin"), std::string::npos) << f.status().message();
  EXPECT_NE(f.status().message().find(std::to_string(end_of_first + 8)), std::string::npos) << f.status().message();
}

}  // namespace
}  // namespace ultron
