// ultron synth: writes the built-in sample.
#include <chrono>
#include <cmath>
#include <thread>

#include "cli_util.h"
#include "ultron/frame_sink.h"
#include "ultron/sample.h"

namespace ultron::cli {
namespace {

struct SynthOptions {
  std::string kind = "constant";
  std::string output;
  size_t frames = 30;
  double fps = 30;
  double detail = 1.0;
  bool ascii = false;
  bool realtime = false;
};

int run_synth(const SynthOptions& o) {
  auto kind = parse_sample_kind(o.kind);
  if (!kind.ok()) return report(kind.status());
  if (!(o.detail > 0 && o.detail <= 16)) return report(invalid_argument("--detail must be in (0, 16]"));
  FrameSinkOptions sink_options;
  sink_options.ascii = o.ascii;
  auto sink = open_frame_sink(o.output, sink_options);
  if (!sink.ok()) return report(sink.status());
  SampleOptions s;
  s.kind = *kind;
  s.fps = o.fps;
  s.detail = o.detail;
  const auto start = std::chrono::steady_clock::now();
  for (size_t i = 0; i < o.frames; ++i) {
    Mesh m = make_sample_frame(s, i);
    // The varying sample's grid can be too coarse to cross the surface at
    // all (QA: --detail 0.001 wrote empty PLYs and said it wrote frames).
    if (m.triangles.empty()) {
      char detail[32];
      std::snprintf(detail, sizeof detail, "%g", o.detail);
      return report(invalid_argument(std::string("--detail ") + detail + " is too coarse: frame " + std::to_string(i) +
                                     " of the " + o.kind + " sample has no triangle"));
    }
    const double t = static_cast<double>(i) / o.fps;
    if (o.realtime) std::this_thread::sleep_until(start + std::chrono::duration<double>(t));
    Status st = (*sink)->write(i, m, t);
    if (!st.ok()) return report(st);
  }
  if (o.output != "-")
    std::fprintf(stderr, "ultron synth: wrote %zu %s frames to %s\n", o.frames, o.kind.c_str(), o.output.c_str());
  return 0;
}

}  // namespace

void register_synth(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<SynthOptions>();
  CLI::App* c = root.add_subcommand("synth", "Write the built-in sample sequence (no external data needed)");
  c->add_option("--kind", o->kind, "constant (one connectivity, skinned) or varying (re-meshed every frame)")
      ->capture_default_str();
  c->add_option("-o,--output", o->output, "Directory, pattern (frame_%05d.ply) or - for a PLY stream on stdout")
      ->required()
      ->check(a_path());
  c->add_option("--frames", o->frames, "Number of frames")->capture_default_str()->transform(integer_in(1, 1000000));
  c->add_option("--fps", o->fps, "Frame rate; each frame carries its time")
      ->capture_default_str()
      ->check(number_in(kMinFps, kMaxFps, "a frame rate"));
  c->add_option("--detail", o->detail, "Tessellation density (1 = about 10k vertices)")
      ->capture_default_str()
      ->check(number_in(0, 16, "a density"));
  c->add_flag("--ascii", o->ascii, "Write ascii PLY instead of binary little-endian");
  c->add_flag("--realtime", o->realtime, "Emit frames at the frame rate, like a live capture");
  c->callback([o, &exit_code] { exit_code = run_synth(*o); });
}

}  // namespace ultron::cli
