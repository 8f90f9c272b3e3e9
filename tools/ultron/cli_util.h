// Shared plumbing of the subcommands: one-line errors, ranges, progress.
#pragma once

#include <CLI/CLI.hpp>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

#include "cli_checks.h"
#include "ultron/status.h"

namespace ultron::cli {

// Prints "ultron: <message>" on stderr and returns the exit code for it.
int report(const Status& status);
int report_error(const std::string& message);

// A stream that ends without its footer was not closed by its writer (it
// crashed, was stopped, or is still writing) or was cut: its complete
// segments were decoded (and `done` with: "written", "measured"), but frames
// after them may be missing, so it is not a clean end (exit 1).
Status not_closed(const std::string& name, const char* done);

// How deeply `json` nests arrays and objects (brackets outside strings).
// Metadata is held to kMaxMetadataDepth: nlohmann's copies and printing
// recurse, and 5000 levels overflowed the stack of `ultron info --json` (QA).
size_t json_depth(std::string_view json);
constexpr size_t kMaxMetadataDepth = 64;

// "A:B" (0-based, inclusive), "A:" (to the end) or "A" (one).
struct Range {
  uint64_t first = 0;
  std::optional<uint64_t> last;  // nullopt: to the end
  bool contains(uint64_t i) const { return i >= first && (!last || i <= *last); }
};
Result<Range> parse_range(const std::string& text);

// The library's kInvalidArgument (a mesh the codec or the metric cannot take)
// is bad input data for the command, exit 1, not a bad command line.
Status as_data_error(const Status& s);

// `s` prefixed with the file it is about, unless its message names it already
// ("cannot open PATH").
Status about_file(const std::string& path, const Status& s);

// Both paths name one existing file (hard links and ./a against a too).
bool same_file(const std::string& a, const std::string& b);

// A file or directory name: an empty one ("-o \"\"", an unset variable) is a
// bad command line (exit 2), not a file that cannot be created.
CLI::Validator a_path();

// A value read by `parse` (text -> Result<T>), refused with parse's reason
// as the command line is read (exit 2).
template <class Parse>
CLI::Validator parsed_by(Parse parse, const std::string& name) {
  return CLI::Validator(
      [parse](std::string& text) {
        const auto r = parse(text);
        return r.ok() ? std::string() : r.status().message();
      },
      name);
}

// A range as parse_range reads it, checked as the command line is read: an
// empty one ("--segments ''") is refused (exit 2), not taken for no range.
CLI::Validator a_range();

// --fps of encode and synth: a second's frames from a thousandth to a million.
constexpr double kMinFps = 0.001, kMaxFps = 1e6;

// Exit codes: 0 ok, 1 the work failed (bad input, I/O), 2 bad command line.
constexpr int kExitFailure = 1;
constexpr int kExitUsage = 2;

// Registers one subcommand; its callback stores the exit code in `exit_code`.
using Registrar = void (*)(CLI::App& root, int& exit_code);

}  // namespace ultron::cli
