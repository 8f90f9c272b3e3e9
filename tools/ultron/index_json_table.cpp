#include "index_json_table.h"

#include <nlohmann/json.hpp>

namespace ultron::cli {

std::optional<SeekTable> parse_index_json(const std::vector<uint8_t>& body) {
  const nlohmann::json j = nlohmann::json::parse(body.begin(), body.end(), nullptr, false);
  if (!j.is_object() || !j.contains("segments") || !j["segments"].is_array()) return std::nullopt;
  // Byte counts as JSON's non-negative integers only, far inside 64 bits (QA:
  // 1e300 was cast to an integer, and -1 wrapped into a range reaching the
  // end of 64 bits).
  auto count = [](const nlohmann::json& o, const char* key) -> std::optional<uint64_t> {
    const auto it = o.find(key);
    if (it == o.end() || !it->is_number_unsigned()) return std::nullopt;
    const uint64_t v = it->get<uint64_t>();
    if (v > (uint64_t(1) << 62)) return std::nullopt;
    return v;
  };
  SeekTable t;
  const auto closed = j.find("closed");
  const std::optional<uint64_t> prefix = count(j, "prefix_size");
  if (closed == j.end() || !closed->is_boolean() || !prefix || *prefix == 0) return std::nullopt;
  t.closed = closed->get<bool>();
  t.prefix_size = *prefix;
  for (const auto& s : j["segments"]) {
    if (!s.is_object()) return std::nullopt;
    const std::optional<uint64_t> number = count(s, "number"), offset = count(s, "offset"), size = count(s, "size");
    if (!number || !offset || !size || *size == 0) return std::nullopt;
    IndexEntry e;
    e.number = *number;
    e.offset = *offset;
    e.size = *size;
    t.segments.push_back(e);
  }
  return t;
}

}  // namespace ultron::cli
