// ultron verify: every checksum and the index; --repair completes a file whose
// writer never closed it.
#include <algorithm>

#include "cli_util.h"
#include "ultron/container.h"

namespace ultron::cli {
namespace {

struct VerifyOptions {
  std::vector<std::string> inputs;
  bool repair = false;
};

// Prints one line per problem; returns whether the file is complete and valid.
Result<bool> check(const std::string& path) {
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<UltReader> r, UltReader::open_file(path, {}, OpenMode::kVerify));
  for (const ChunkProblem& p : r->problems()) std::printf("%s: %s\n", path.c_str(), printable(p.message).c_str());
  if (const std::optional<uint64_t> chained = r->another_stream_at())
    std::printf("%s: more than one stream; verify and --repair take one: split the file at byte %llu (head -c %llu, "
                "tail -c +%llu)\n",
                path.c_str(), static_cast<unsigned long long>(*chained), static_cast<unsigned long long>(*chained),
                static_cast<unsigned long long>(*chained + 1));
  else if (!r->has_footer())
    std::printf("%s: no valid index and footer at its end (not closed by its writer, damaged, or followed by more "
                "bytes); --repair adds them\n",
                path.c_str());
  const bool ok = r->has_footer() && r->problems().empty();
  if (ok)
    std::printf("%s: ok: %zu segments, %llu frames, %llu bytes, every checksum and the index valid\n", path.c_str(),
                r->segments().size(), static_cast<unsigned long long>(r->total_frames()),
                static_cast<unsigned long long>(r->size()));
  return ok;
}

int repair(const std::string& path) {
  auto outcome = repair_file(path);
  if (!outcome.ok()) return report(about_file(path, outcome.status()));
  if (!outcome->changed) {
    std::printf("%s: ok: %zu segments, nothing to repair\n", path.c_str(), outcome->segments);
    return 0;
  }
  std::printf("%s: repaired: %zu segments, %llu frames kept; %llu bytes cut after byte %llu; index and footer added\n",
              path.c_str(), outcome->segments, static_cast<unsigned long long>(outcome->frames),
              static_cast<unsigned long long>(outcome->dropped_bytes),
              static_cast<unsigned long long>(outcome->kept_bytes));
  return 0;
}

int run_verify(const VerifyOptions& o) {
  int exit_code = 0;
  for (const std::string& path : o.inputs) {
    if (o.repair) {
      exit_code = std::max(exit_code, repair(path));
      continue;
    }
    Result<bool> ok = check(path);
    if (!ok.ok())
      exit_code = std::max(exit_code, report(about_file(path, ok.status())));
    else if (!*ok)
      exit_code = std::max(exit_code, kExitFailure);
  }
  return exit_code;
}

}  // namespace

void register_verify(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<VerifyOptions>();
  CLI::App* c = root.add_subcommand("verify", "Check every checksum and the index of .ult files (exit 1 on a problem)");
  c->add_option("FILE", o->inputs, ".ult files")->required()->check(a_path());
  c->add_flag("--repair", o->repair,
              "Append index and footer to a file that lacks them (cutting an incomplete last chunk); refuses files it "
              "cannot make valid");
  c->callback([o, &exit_code] { exit_code = run_verify(*o); });
}

}  // namespace ultron::cli
