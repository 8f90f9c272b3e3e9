// Frames the benchmarks run on: $ENV_VAR (a directory of PLY frames), else
// ../shared/data/DEFAULT when present, else the built-in sample.
#pragma once

#include <sys/stat.h>

#include <cstdio>
#include <cstdlib>
#include <string>
#include <vector>

#include "ultron/frame_source.h"
#include "ultron/sample.h"

namespace ultron::bench {

inline std::vector<Mesh> load_frames(const char* env_var, const char* shared_name, size_t max_frames,
                                     SampleKind fallback) {
  std::vector<Mesh> out;
  std::string dir;
  if (const char* env = std::getenv(env_var)) {
    dir = env;
  } else {
    struct stat st;
    const std::string shared = std::string(ULTRON_SOURCE_DIR) + "/../shared/data/" + shared_name;
    if (::stat(shared.c_str(), &st) == 0) dir = shared;
  }
  if (!dir.empty()) {
    auto src = open_frame_source({dir});
    while (src.ok() && out.size() < max_frames) {
      auto f = (*src)->next();
      if (!f.ok() || !*f) break;
      out.push_back(std::move((*f)->mesh));
    }
  }
  if (out.size() < 2) {
    out.clear();
    dir.clear();
    SampleOptions o;
    o.kind = fallback;
    for (size_t i = 0; i < max_frames; ++i) out.push_back(make_sample_frame(o, i));
  }
  std::fprintf(stderr, "%zu frames of %zu vertices from %s\n", out.size(), out[0].vertex_count(),
               dir.empty() ? "the built-in sample" : dir.c_str());
  return out;
}

}  // namespace ultron::bench
