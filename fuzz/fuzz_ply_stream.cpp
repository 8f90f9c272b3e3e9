// PlyStreamReader over a byte source that hands out the input in pieces of
// sizes derived from the input: the frames and the error (with its byte
// offset) must be those of a one-shot read, whatever the split.
// Input: byte 0 picks the largest piece, bytes 1-2 seed the piece sizes, the
// rest is the stream.
#include <algorithm>

#include "fuzz_util.h"
#include "ultron/ply.h"

using namespace ultron;

namespace {

class ChoppySource : public ByteSource {
 public:
  ChoppySource(const uint8_t* data, size_t size, size_t max_piece, uint64_t seed)
      : data_(data), size_(size), max_piece_(max_piece), rng_(seed) {}
  Result<size_t> read(uint8_t* dst, size_t capacity) override {
    if (pos_ == size_ || capacity == 0) return size_t{0};
    size_t n = 1 + rng_.below(max_piece_);
    n = std::min({n, capacity, size_ - pos_});
    std::memcpy(dst, data_ + pos_, n);
    pos_ += n;
    return n;
  }
  std::string name() const override { return "stream"; }

 private:
  const uint8_t* data_;
  size_t size_, pos_ = 0, max_piece_;
  fuzz::Rng rng_;
};

struct Outcome {
  std::vector<Frame> frames;
  Status end;  // ok: clean end
  uint64_t consumed = 0;
};

Outcome read_all(ByteSource& source) {
  Outcome out;
  PlyStreamReader reader(source);
  for (int i = 0; i < 64; ++i) {
    Result<std::optional<Frame>> f = reader.next();
    if (!f.ok()) {
      out.end = f.status();
      break;
    }
    if (!*f) break;
    out.frames.push_back(std::move(**f));
  }
  out.consumed = reader.bytes_consumed();
  return out;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const size_t kPieces[] = {1, 2, 3, 7, 16, 61, 512, 4096, 65536, 1 << 20};
  fuzz::Bytes in(data, size);
  const size_t max_piece = kPieces[in.u8() % (sizeof kPieces / sizeof kPieces[0])];
  const uint64_t seed = in.u16();
  const uint8_t* stream = in.data();
  const size_t n = in.left();

  MemoryByteSource whole(stream, n, "stream");
  ChoppySource choppy(stream, n, max_piece, seed);
  const Outcome a = read_all(whole), b = read_all(choppy);
  if (!a.end.ok()) fuzz::check_error(a.end);
  FUZZ_CHECK(a.end.code() == b.end.code() && a.end.message() == b.end.message(),
             "'" + a.end.message() + "' vs '" + b.end.message() + "'");
  FUZZ_CHECK(a.frames.size() == b.frames.size());
  for (size_t i = 0; i < a.frames.size(); ++i) {
    const Frame &x = a.frames[i], &y = b.frames[i];
    fuzz::check_mesh_read(x.mesh);
    FUZZ_CHECK(fuzz::same_mesh(x.mesh, y.mesh), "frame " + std::to_string(i));
    FUZZ_CHECK(x.name == y.name && x.time_seconds == y.time_seconds);
    FUZZ_CHECK(x.polygons_triangulated == y.polygons_triangulated && x.faces_skipped == y.faces_skipped);
  }
  if (a.end.ok()) FUZZ_CHECK(a.consumed == b.consumed);
  return 0;
}
