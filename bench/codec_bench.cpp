// Encode and decode throughput of the segment codec, and Draco's per-frame
// decoder on the same frames in the same process (the decode-speed target is
// a ratio between the two).
//   codec_bench [--benchmark_filter=...]      frames: $ULTRON_BENCH_DATA (a
//   directory of PLY frames), else ../shared/data/vlasic-samba, else the
//   built-in sample.
#include <benchmark/benchmark.h>

#include "bench_frames.h"
#include "draco/compression/decode.h"
#include "draco/compression/encode.h"
#include "draco/mesh/mesh.h"
#include "ultron/codec.h"

namespace {

using namespace ultron;

const std::vector<Mesh>& frames() {
  static const std::vector<Mesh> frames =
      bench::load_frames("ULTRON_BENCH_DATA", "vlasic-samba", 60, SampleKind::kConstant);
  return frames;
}

std::vector<const Mesh*> segment(size_t length) {
  std::vector<const Mesh*> s;
  for (size_t i = 0; i < length && i < frames().size(); ++i) s.push_back(&frames()[i]);
  return s;
}

void set_counters(benchmark::State& state, size_t frame_count, size_t vertices_per_frame) {
  state.counters["frames/s"] = benchmark::Counter(double(frame_count), benchmark::Counter::kIsIterationInvariantRate);
  state.counters["vertices/s"] =
      benchmark::Counter(double(frame_count * vertices_per_frame), benchmark::Counter::kIsIterationInvariantRate);
}

void BM_UltronEncode(benchmark::State& state) {
  const auto seg = segment(static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    auto e = encode_segment(seg, CodecOptions{});
    if (!e.ok()) state.SkipWithError(e.status().message().c_str());
    benchmark::DoNotOptimize(e);
  }
  set_counters(state, seg.size(), seg[0]->vertex_count());
}

void BM_UltronDecode(benchmark::State& state) {
  const auto seg = segment(static_cast<size_t>(state.range(0)));
  auto e = encode_segment(seg, CodecOptions{});
  if (!e.ok()) {
    state.SkipWithError(e.status().message().c_str());
    return;
  }
  for (auto _ : state) {
    auto d = decode_segment(e->payload.data(), e->payload.size(), static_cast<uint32_t>(seg.size()));
    if (!d.ok()) state.SkipWithError(d.status().message().c_str());
    benchmark::DoNotOptimize(d);
  }
  set_counters(state, seg.size(), seg[0]->vertex_count());
  state.counters["bytes/frame"] = double(e->payload.size()) / double(seg.size());
}

// draco_encoder -qp 10 -cl 7, one frame at a time.
std::vector<draco::EncoderBuffer> draco_frames(size_t count) {
  std::vector<draco::EncoderBuffer> out;
  for (size_t f = 0; f < count && f < frames().size(); ++f) {
    const Mesh& m = frames()[f];
    draco::Mesh dm;
    dm.set_num_points(static_cast<uint32_t>(m.vertex_count()));
    draco::GeometryAttribute ga;
    ga.Init(draco::GeometryAttribute::POSITION, nullptr, 3, draco::DT_FLOAT32, false, 12, 0);
    const int att = dm.AddAttribute(ga, true, static_cast<uint32_t>(m.vertex_count()));
    for (uint32_t i = 0; i < m.vertex_count(); ++i)
      dm.attribute(att)->SetAttributeValue(draco::AttributeValueIndex(i), &m.positions[3 * i]);
    for (size_t t = 0; t < m.triangle_count(); ++t) {
      draco::Mesh::Face face;
      for (int k = 0; k < 3; ++k) face[k] = draco::PointIndex(m.triangles[3 * t + k]);
      dm.AddFace(face);
    }
    draco::Encoder enc;
    enc.SetSpeedOptions(3, 3);
    enc.SetAttributeQuantization(draco::GeometryAttribute::POSITION, 10);
    draco::EncoderBuffer buf;
    if (!enc.EncodeMeshToBuffer(dm, &buf).ok()) break;
    out.push_back(std::move(buf));
  }
  return out;
}

void BM_DracoDecode(benchmark::State& state) {
  const auto encoded = draco_frames(static_cast<size_t>(state.range(0)));
  for (auto _ : state) {
    for (const auto& buf : encoded) {
      draco::DecoderBuffer in;
      in.Init(buf.data(), buf.size());
      draco::Decoder dec;
      auto m = dec.DecodeMeshFromBuffer(&in);
      if (!m.ok()) state.SkipWithError("draco decode failed");
      benchmark::DoNotOptimize(m);
    }
  }
  set_counters(state, encoded.size(), frames()[0].vertex_count());
  size_t bytes = 0;
  for (const auto& b : encoded) bytes += b.size();
  state.counters["bytes/frame"] = double(bytes) / double(encoded.size());
}

}  // namespace

// Wall-clock time: the predictor works on two threads, and the rates
// (frames/s) divide by the measured time, which would otherwise be the
// calling thread's CPU time alone.
BENCHMARK(BM_UltronEncode)->Arg(1)->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_UltronDecode)->Arg(1)->Arg(10)->Arg(30)->Arg(60)->Unit(benchmark::kMillisecond)->UseRealTime();
BENCHMARK(BM_DracoDecode)->Arg(30)->Unit(benchmark::kMillisecond)->UseRealTime();
