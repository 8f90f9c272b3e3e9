#include "index_json.h"

#include <nlohmann/json.hpp>

namespace ultron::server {

std::string render_index_json(const IndexView& v) {
  nlohmann::json segments = nlohmann::json::array();
  uint64_t frames = 0;
  if (v.segments) {
    for (const IndexEntry& e : *v.segments) {
      frames += e.frame_count;
      segments.push_back({{"number", e.number},
                          {"offset", e.offset},
                          {"size", e.size},
                          {"first_frame", e.first_frame},
                          {"frames", e.frame_count},
                          {"first_timestamp", e.first_timestamp},
                          {"first_time_s", static_cast<double>(e.first_timestamp) * v.timebase_num / v.timebase_den}});
    }
  }
  const nlohmann::json j = {{"name", v.name},         {"bytes", v.bytes},
                            {"closed", v.closed},     {"live", v.live},
                            {"timebase", {v.timebase_num, v.timebase_den}},
                            {"prefix_size", v.prefix_size},
                            {"frames", frames},       {"segments", std::move(segments)}};
  // Invalid UTF-8 in a file name is replaced rather than thrown on.
  return j.dump(-1, ' ', false, nlohmann::json::error_handler_t::replace) + "\n";
}

}  // namespace ultron::server
