// ultron eval REF TEST: frame-by-frame geometric error (design.md §6).
#include <nlohmann/json.hpp>
#include <thread>

#include "cli_util.h"
#include "eval_input.h"
#include "ultron/metrics.h"

namespace ultron::cli {
namespace {

struct EvalOptions {
  std::string reference;
  std::string test;
  bool json = false;
  unsigned jobs = 0;
  double samples_per_triangle = 1.0;
};

nlohmann::json optional_number(const std::optional<double>& v) { return v ? nlohmann::json(*v) : nlohmann::json(); }

int run_eval(const EvalOptions& o) {
  std::vector<std::string> problems;
  auto ref = open_eval_input(o.reference, &problems);
  if (!ref.ok()) return report(ref.status());
  auto test = open_eval_input(o.test, &problems);
  if (!test.ok()) return report(test.status());
  for (const std::string& p : problems) std::fprintf(stderr, "ultron: %s\n", printable(p).c_str());
  SamplingOptions sampling;
  sampling.samples_per_triangle = o.samples_per_triangle;
  const unsigned jobs = o.jobs ? o.jobs : std::max(1u, std::thread::hardware_concurrency());

  std::vector<FrameError> errors;
  std::vector<size_t> numbers;  // of the frames in `errors`: a frame that cannot be measured has no row
  size_t frames_read = 0;
  bool failed = !problems.empty();
  KgErrorAccumulator kg;
  std::string count_mismatch;
  for (bool done = false; !done;) {
    // Read a batch of frame pairs, measure them in parallel, keep going.
    // A frame that cannot be read (a damaged segment, a bad file) ends the
    // comparison there: what was measured is printed, with exit 1 (QA: a
    // damaged segment printed no table at all). Later frames would not pair
    // with the right ones.
    std::vector<Frame> refs, tests;
    while (refs.size() < jobs) {
      auto r = (*ref)->next();
      auto t = r.ok() ? (*test)->next() : Result<std::optional<Frame>>(std::optional<Frame>());
      if (!r.ok() || !t.ok()) {
        report(!r.ok() ? r.status() : t.status());
        failed = true;
        done = true;
        break;
      }
      if (!*r || !*t) {
        if (*r || *t) {
          count_mismatch = std::string(*r ? "TEST" : "REF") + " ends after " +
                           std::to_string(frames_read + refs.size()) + " frames, the other has more";
        }
        done = true;
        break;
      }
      refs.push_back(std::move(**r));
      tests.push_back(std::move(**t));
    }
    std::vector<Result<FrameError>> batch(refs.size(), Result<FrameError>(FrameError{}));
    std::vector<std::thread> threads;
    for (size_t i = 0; i < refs.size(); ++i) {
      threads.emplace_back([&, i] { batch[i] = measure_frame_error(refs[i].mesh, tests[i].mesh, sampling); });
    }
    for (auto& th : threads) th.join();
    // A frame the metric cannot take (no triangle with area) is said and
    // left out; the others are measured (QA: one such frame hid them all).
    for (size_t i = 0; i < refs.size(); ++i, ++frames_read) {
      if (!batch[i].ok()) {
        report(as_data_error(batch[i].status()).with_context("frame " + std::to_string(frames_read) + " not measured"));
        failed = true;
        continue;
      }
      errors.push_back(*batch[i]);
      numbers.push_back(frames_read);
      kg.add(refs[i].mesh, tests[i].mesh);
    }
  }
  if (errors.empty()) return failed ? kExitFailure : report_error("no frames to compare");  // (said already why)
  const SequenceSummary s = summarize(errors, kg.value());

  if (o.json) {
    nlohmann::json out;
    out["reference"] = o.reference;
    out["test"] = o.test;
    out["psnr_cap_db"] = kPsnrCapDb;
    for (size_t i = 0; i < errors.size(); ++i) {
      const FrameError& e = errors[i];
      out["frames"].push_back({{"frame", numbers[i]},
                               {"psnr_db", capped_psnr(e.psnr_db)},
                               {"rms", e.rms},
                               {"mean", e.mean},
                               {"hausdorff", e.hausdorff},
                               {"peak", e.peak},
                               {"vertex_max", optional_number(e.vertex_max)},
                               {"vertex_rms", optional_number(e.vertex_rms)},
                               {"color_psnr_db", optional_number(e.color_psnr_db ? std::optional<double>(capped_psnr(*e.color_psnr_db)) : std::nullopt)},
                               {"color_rms", optional_number(e.color_rms)}});
    }
    out["summary"] = {{"frames", s.frames},
                      {"psnr_db_mean", s.psnr_db_mean},
                      {"psnr_db_min", s.psnr_db_min},
                      {"rms", s.rms},
                      {"mean", s.mean},
                      {"hausdorff_max", s.hausdorff_max},
                      {"vertex_max", optional_number(s.vertex_max)},
                      {"vertex_rms", optional_number(s.vertex_rms)},
                      {"kg_error", optional_number(s.kg_error)},
                      {"color_psnr_db_mean", optional_number(s.color_psnr_db_mean)},
                      {"color_rms", optional_number(s.color_rms)}};
    // Paths are bytes: ASCII out, bytes that are not UTF-8 replaced.
    std::printf("%s\n", out.dump(1, ' ', true, nlohmann::json::error_handler_t::replace).c_str());
  } else {
    // Colour columns only when the frames carry colours.
    const bool colors = s.color_rms.has_value();
    std::printf("%6s %10s %12s %12s %12s %12s%s\n", "frame", "psnr_db", "rms", "mean", "hausdorff", "vertex_max",
                colors ? "  color_psnr_db    color_rms" : "");
    for (size_t i = 0; i < errors.size(); ++i) {
      const FrameError& e = errors[i];
      char vmax[32] = "-";
      if (e.vertex_max) std::snprintf(vmax, sizeof vmax, "%.6g", *e.vertex_max);
      char color[64] = "";
      if (colors) std::snprintf(color, sizeof color, " %14.3f %12.6g", capped_psnr(*e.color_psnr_db), *e.color_rms);
      std::printf("%6zu %10.3f %12.6g %12.6g %12.6g %12s%s\n", numbers[i], capped_psnr(e.psnr_db), e.rms, e.mean, e.hausdorff,
                  vmax, color);
    }
    std::printf("summary: %zu frames, PSNR mean %.3f dB, min %.3f dB, RMS %.6g, Hausdorff max %.6g", s.frames,
                s.psnr_db_mean, s.psnr_db_min, s.rms, s.hausdorff_max);
    if (s.vertex_max) std::printf(", vertex max %.6g, vertex RMS %.6g", *s.vertex_max, *s.vertex_rms);
    if (s.kg_error) std::printf(", KG error %.4f%%", *s.kg_error);
    if (colors) std::printf(", colour PSNR mean %.3f dB, colour RMS %.4g", *s.color_psnr_db_mean, *s.color_rms);
    std::printf("\n(PSNR peak = bounding-box diagonal of the reference frame's surface%s; identical frames report %.0f dB)\n",
                colors ? ", colour PSNR peak = 255" : "", kPsnrCapDb);
  }
  if (!count_mismatch.empty()) return report_error(count_mismatch);
  return failed ? kExitFailure : 0;
}

}  // namespace

void register_eval(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<EvalOptions>();
  CLI::App* c = root.add_subcommand("eval", "Geometric (and colour) error of TEST frames against REF frames (any connectivity)");
  c->add_option("REF", o->reference, "Reference frames: directory, pattern, or .ult")->required()->check(a_path());
  c->add_option("TEST", o->test, "Frames to measure: directory, pattern, or .ult")->required()->check(a_path());
  c->add_flag("--json", o->json, "Print JSON instead of a table");
  c->add_option("-j,--jobs", o->jobs, "Frames measured in parallel (default: one per core)")->transform(integer_in(0, 1024));
  c->add_option("--samples-per-triangle", o->samples_per_triangle,
                "Area-uniform surface samples per triangle, besides the vertices")
      ->capture_default_str()
      ->check(number_in(0, 64));
  c->callback([o, &exit_code] { exit_code = run_eval(*o); });
}

}  // namespace ultron::cli
