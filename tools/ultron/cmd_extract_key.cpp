// ultron extract-key: a segment's key frame as a plain Draco file.
#include <sys/stat.h>
#include <unistd.h>

#include "cli_util.h"
#include "ultron/byte_source.h"
#include "ultron/codec.h"
#include "ultron/container.h"

namespace ultron::cli {
namespace {

struct ExtractOptions {
  std::string input;
  uint64_t segment = 0;
  std::string output;
};

int run_extract(const ExtractOptions& o) {
  if (o.output != "-" && same_file(o.input, o.output)) return report(invalid_argument("-o must not be the input file"));
  // A bad -o is a bad command line (exit 2), as for encode and cut (QA: exit 1).
  struct stat st;
  if (o.output != "-" && ::stat(o.output.c_str(), &st) == 0 && S_ISDIR(st.st_mode))
    return report(invalid_argument(o.output + ": is a directory; -o names the .drc file to write"));
  auto reader = UltReader::open_file(o.input);
  if (!reader.ok()) return report(about_file(o.input, reader.status()));
  // Another codec's payload would be misread as a version number of ours.
  if ((*reader)->header().codec_id != kSegmentCodecId)
    return report(unsupported(o.input + ": segments of codec " + fourcc_name((*reader)->header().codec_id) +
                              ", not Ultron's: no Draco key frame to extract"));
  const auto& segs = (*reader)->segments();
  for (size_t i = 0; i < segs.size(); ++i) {
    if (segs[i].number != o.segment) continue;
    auto packet = (*reader)->read_segment(i);
    if (!packet.ok()) return report(about_file(o.input, packet.status()));
    auto key = extract_key_frame(packet->payload.data(), packet->payload.size());
    if (!key.ok()) return report(key.status().with_context(o.input + ": segment " + std::to_string(o.segment)));
    if (o.output == "-") {
      if (isatty(STDOUT_FILENO)) return report(invalid_argument("refusing to write a .drc to a terminal; use -o FILE"));
      FdByteSink out(STDOUT_FILENO, "stdout");
      Status s = out.write(key->data(), key->size());
      if (s.ok()) s = out.flush();
      return s.ok() ? 0 : report(s);
    }
    Status s = write_file_bytes(o.output, key->data(), key->size());
    if (!s.ok()) return report(s);
    return 0;
  }
  return report(invalid_argument(o.input + ": no segment " + std::to_string(o.segment) + " (" +
                                 std::to_string(segs.size()) + " segments)"));
}

}  // namespace

void register_extract_key(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<ExtractOptions>();
  CLI::App* c = root.add_subcommand("extract-key", "Write a segment's key frame as a Draco file (.drc) for draco_decoder");
  c->add_option("FILE", o->input, "The .ult")->required()->check(a_path());
  c->add_option("--segment", o->segment, "Segment number")->required()->transform(integer_in(0, UINT64_MAX));
  c->add_option("-o,--output", o->output, "Output .drc, or - for stdout")->required()->check(a_path());
  c->callback([o, &exit_code] { exit_code = run_extract(*o); });
}

}  // namespace ultron::cli
