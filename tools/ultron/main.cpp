// ultron: the command-line front end. Each subcommand lives in cmd_<name>.cpp.
#include <CLI/CLI.hpp>
#include <cerrno>
#include <csignal>
#include <cstdio>
#include <cstring>
#include <string>

#include "cli_util.h"
#include "ultron/frame_buffers.h"
#include "ultron/standard_streams.h"

namespace ultron::cli {
void register_synth(CLI::App& root, int& exit_code);
void register_info(CLI::App& root, int& exit_code);
void register_cut(CLI::App& root, int& exit_code);
void register_verify(CLI::App& root, int& exit_code);
void register_decode(CLI::App& root, int& exit_code);
void register_extract_key(CLI::App& root, int& exit_code);
void install_codec_summary();
#ifdef ULTRON_HAVE_ENCODER
void register_encode(CLI::App& root, int& exit_code);
void register_eval(CLI::App& root, int& exit_code);
#endif
}  // namespace ultron::cli

int main(int argc, char** argv) {
  ultron::occupy_closed_standard_streams();
  // A reader that goes away (head, a closed socket) is an error value from write(), not a signal.
  std::signal(SIGPIPE, SIG_IGN);
  ultron::keep_frame_buffers();
  CLI::App app{"Ultron: streaming codec for 3D mesh sequences", "ultron"};
  app.set_version_flag("--version", std::string("ultron ") + ULTRON_VERSION);
  app.require_subcommand(1);
  int exit_code = 0;
  ultron::cli::install_codec_summary();
  ultron::cli::register_synth(app, exit_code);
#ifdef ULTRON_HAVE_ENCODER
  ultron::cli::register_encode(app, exit_code);
#endif
  ultron::cli::register_decode(app, exit_code);
  ultron::cli::register_info(app, exit_code);
  ultron::cli::register_cut(app, exit_code);
  ultron::cli::register_verify(app, exit_code);
  ultron::cli::register_extract_key(app, exit_code);
#ifdef ULTRON_HAVE_ENCODER
  ultron::cli::register_eval(app, exit_code);
#endif
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help and --version print as CLI11 does; a bad command line is one
    // line, like every other error.
    if (e.get_exit_code() == 0) return app.exit(e);
    std::string what = std::string(e.what()) + " (--help lists the options)";
    if (argc > 1 && argv[1][0] != '-' && app.get_subcommands().empty()) {
      std::string names;
      for (const CLI::App* c : app.get_subcommands({})) names += (names.empty() ? "" : ", ") + c->get_name();
      what = std::string("no command '") + argv[1] + "'; the commands are " + names;
    }
    std::fprintf(stderr, "ultron: %s\n", ultron::printable(what).c_str());
    return ultron::cli::kExitUsage;
  }
  // info, verify and eval answer on stdout through stdio, whose failures
  // (a full disk, a closed pipe) show only at a flush: an answer that was not
  // written is a failed command, as a frame that was not written is.
  errno = 0;
  if (std::fflush(stdout) != 0 || std::ferror(stdout)) {
    std::fprintf(stderr, "ultron: stdout: write failed (%s)\n", errno ? std::strerror(errno) : "an earlier write failed");
    return exit_code != 0 ? exit_code : 1;
  }
  return exit_code;
}
