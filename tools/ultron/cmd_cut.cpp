// ultron cut: a run of segments as a file of its own, by copying bytes.
#include <sys/stat.h>
#include <unistd.h>

#include "cli_util.h"
#include "ultron/container.h"

namespace ultron::cli {
namespace {

struct CutOptions {
  std::string input;
  std::string segments;
  std::string output;
};

// Positions in reader.segments() of the segments numbered range.first..range.last.
Result<std::pair<size_t, size_t>> positions(const UltReader& r, const Range& range, const std::string& text) {
  const std::vector<IndexEntry>& s = r.segments();
  if (s.empty()) return invalid_argument("the file has no segment");
  const std::string have =
      " (the file has segments " + std::to_string(s.front().number) + ":" + std::to_string(s.back().number) + ")";
  auto find = [&](uint64_t number) -> std::optional<size_t> {
    for (size_t i = 0; i < s.size(); ++i)
      if (s[i].number == number) return i;
    return std::nullopt;
  };
  const std::optional<size_t> first = find(range.first);
  if (!first) return invalid_argument("no segment " + std::to_string(range.first) + " for --segments " + text + have);
  const std::optional<size_t> last = range.last ? find(*range.last) : s.size() - 1;
  if (!last) return invalid_argument("no segment " + std::to_string(*range.last) + " for --segments " + text + have);
  return std::make_pair(*first, *last);
}

int run_cut(const CutOptions& o) {
  auto range = parse_range(o.segments);
  if (!range.ok()) return report(range.status());
  if (o.output != "-" && same_file(o.input, o.output)) return report(invalid_argument("-o must not be the input file"));
  auto reader = UltReader::open_file(o.input);
  if (!reader.ok()) return report(reader.status().with_context(o.input));
  // A damaged chunk (not the torn end of a crashed or growing file) would be
  // left out of the cut without a word: a segment the index lists, metadata.
  for (const ChunkProblem& p : (*reader)->problems())
    if (!p.tail) return report(corrupt(o.input + ": " + p.message + " (ultron verify lists every problem)"));
  auto span = positions(**reader, *range, o.segments);
  if (!span.ok()) return report(span.status().with_context(o.input));
  const auto [first, last] = *span;

  // A file is written beside the output and renamed onto it once complete:
  // a cut that fails leaves a file that was there as it was.
  std::unique_ptr<ByteSink> sink;
  std::string partial;
  if (o.output == "-") {
    sink = std::make_unique<FdByteSink>(STDOUT_FILENO, "stdout");
  } else {
    partial = o.output + ".partial-" + std::to_string(::getpid());
    auto file = create_file_sink(partial);
    if (!file.ok()) return report(io_error("cannot create " + o.output));
    sink = std::move(file).value();
  }
  Status spliced = splice_segments(**reader, first, last, *sink);
  if (spliced.ok()) spliced = sink->flush();
  sink.reset();
  if (spliced.ok() && !partial.empty() && ::rename(partial.c_str(), o.output.c_str()) != 0)
    spliced = io_error("cannot write " + o.output);  // with rename's errno
  if (!spliced.ok()) {
    if (!partial.empty()) ::unlink(partial.c_str());  // a partial cut is worse than none
    return report(spliced.with_context(o.input));
  }
  uint64_t frames = 0;
  for (size_t i = first; i <= last; ++i) frames += (*reader)->segments()[i].frame_count;
  struct stat st_out;
  if (o.output != "-" && ::stat(o.output.c_str(), &st_out) == 0)
    std::fprintf(stderr, "ultron cut: wrote %s: %lld bytes, segments %llu:%llu (%zu segments, %llu frames)\n",
                 o.output.c_str(), static_cast<long long>(st_out.st_size),
                 static_cast<unsigned long long>((*reader)->segments()[first].number),
                 static_cast<unsigned long long>((*reader)->segments()[last].number), last - first + 1,
                 static_cast<unsigned long long>(frames));
  return 0;
}

}  // namespace

void register_cut(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<CutOptions>();
  CLI::App* c = root.add_subcommand("cut", "Copy a run of segments into a valid .ult of its own (no re-encoding)");
  c->add_option("FILE", o->input, ".ult file")->required();
  c->add_option("--segments", o->segments, "Segment numbers A:B (inclusive), A: (to the end) or A")->required();
  c->add_option("-o,--output", o->output, "Output .ult, or - for stdout")->required();
  c->callback([o, &exit_code] { exit_code = run_cut(*o); });
}

}  // namespace ultron::cli
