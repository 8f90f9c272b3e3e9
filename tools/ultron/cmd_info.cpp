// ultron info: what a .ult holds, segment by segment, with every checksum checked.
#include <nlohmann/json.hpp>

#include "cli_util.h"
#include "segment_summary.h"
#include "ultron/container.h"

namespace ultron::cli {

namespace {
SegmentSummarizer g_summarizer = nullptr;
}  // namespace

void set_segment_summarizer(SegmentSummarizer summarizer) { g_summarizer = summarizer; }
SegmentSummarizer segment_summarizer() { return g_summarizer; }

namespace {

struct InfoOptions {
  std::string input;
  bool json = false;
};

struct SegmentRow {
  IndexEntry entry;
  Status status;               // reading and verifying the chunk
  int64_t last_timestamp = 0;  // valid when status is ok
  std::optional<SegmentSummary> summary;
  std::string summary_error;
};

double seconds(const StreamHeader& h, int64_t ticks) {
  return static_cast<double>(static_cast<long double>(ticks) * h.timebase_num / h.timebase_den);
}

std::vector<std::string> attribute_names(uint32_t bits) {
  std::vector<std::string> names;
  if (bits & kAttributeNormals) names.push_back("normals");
  if (bits & kAttributeUvs) names.push_back("uvs");
  if (bits & kAttributeColors) names.push_back("colors");
  return names;
}

std::vector<SegmentRow> read_rows(const UltReader& r) {
  std::vector<SegmentRow> rows;
  for (size_t i = 0; i < r.segments().size(); ++i) {
    SegmentRow row;
    row.entry = r.segments()[i];
    Result<SegmentPacket> p = r.read_segment(i);
    row.status = p.status();
    if (p.ok()) {
      row.last_timestamp = p->info.timestamps.back();
      if (g_summarizer) {
        Result<SegmentSummary> s = g_summarizer(r.header(), *p);
        if (s.ok())
          row.summary = *s;
        else
          row.summary_error = s.status().message();
      }
    }
    rows.push_back(std::move(row));
  }
  return rows;
}

nlohmann::json to_json(const InfoOptions& o, const UltReader& r, const std::vector<SegmentRow>& rows) {
  const StreamHeader& h = r.header();
  nlohmann::json out;
  out["file"] = o.input;
  out["bytes"] = r.size();
  out["format_version"] = "1." + std::to_string(r.format_minor_version());
  out["has_footer"] = r.has_footer();
  out["timebase"] = {h.timebase_num, h.timebase_den};
  out["codec"] = fourcc_name(h.codec_id);
  out["codec_version"] = h.codec_version;
  out["attributes"] = attribute_names(h.attributes);
  out["codec_config_bytes"] = h.codec_config.size();
  out["metadata"] = nlohmann::json::array();
  for (const std::string& m : r.metadata()) {
    // Metadata is JSON by the spec; what is not, or nests deeper than the
    // encoder writes, is shown as the string it is.
    if (json_depth(m) > kMaxMetadataDepth) {
      out["metadata"].push_back(m);
      continue;
    }
    nlohmann::json parsed = nlohmann::json::parse(m, nullptr, false);
    out["metadata"].push_back(parsed.is_discarded() ? nlohmann::json(m) : parsed);
  }
  out["segments"] = nlohmann::json::array();
  bool checksums_ok = true;
  for (size_t i = 0; i < rows.size(); ++i) {
    const SegmentRow& row = rows[i];
    const IndexEntry& e = row.entry;
    nlohmann::json s = {{"index", i},
                        {"number", e.number},
                        {"offset", e.offset},
                        {"size", e.size},
                        {"frames", e.frame_count},
                        {"first_frame", e.first_frame},
                        {"first_timestamp", e.first_timestamp},
                        {"first_time_s", seconds(h, e.first_timestamp)},
                        {"ok", row.status.ok()}};
    if (row.status.ok())
      s["last_timestamp"] = row.last_timestamp;
    else
      s["error"] = row.status.message();
    if (row.summary) {
      s["key_vertices"] = row.summary->key_vertices;
      s["key_faces"] = row.summary->key_faces;
      s["attributes"] = attribute_names(row.summary->attributes);
    }
    if (!row.summary_error.empty()) s["codec_error"] = row.summary_error;
    checksums_ok = checksums_ok && row.status.ok();
    out["segments"].push_back(std::move(s));
  }
  out["segments_count"] = rows.size();
  out["frames"] = r.total_frames();
  out["checksums_ok"] = checksums_ok;
  out["problems"] = nlohmann::json::array();
  for (const ChunkProblem& p : r.problems()) out["problems"].push_back({{"offset", p.offset}, {"message", p.message}});
  return out;
}

void print_text(const InfoOptions& o, const UltReader& r, const std::vector<SegmentRow>& rows) {
  const StreamHeader& h = r.header();
  std::printf(
      "%s: %llu bytes, .ult format 1.%u, %s\n", o.input.c_str(), static_cast<unsigned long long>(r.size()),
      r.format_minor_version(),
      r.has_footer() ? "closed (index and footer valid)" : "not closed (no valid index: segments found by scanning)");
  auto listed = [](uint32_t bits) {
    std::string text;
    for (const std::string& a : attribute_names(bits)) text += (text.empty() ? "" : ", ") + a;
    return text.empty() ? std::string("none") : text;
  };
  // A live encoder writes the header before its first frame, so the header
  // may declare nothing the segments then carry: both are shown.
  uint32_t carried = 0;
  bool all_read = !rows.empty();  // (another codec's segments, or bad ones, say nothing)
  for (const SegmentRow& row : rows) {
    if (row.summary) carried |= row.summary->attributes;
    all_read = all_read && row.summary;
  }
  std::string attributes = listed(h.attributes);
  if (all_read && carried != h.attributes)
    attributes = listed(carried) + " in the segments (" + (h.attributes ? attributes : "none") + " declared)";
  std::printf("stream: codec %s version %u, time base %u/%u s, attributes %s, codec config %zu bytes\n",
              fourcc_name(h.codec_id).c_str(), h.codec_version, h.timebase_num, h.timebase_den, attributes.c_str(),
              h.codec_config.size());
  for (const std::string& m : r.metadata()) std::printf("metadata: %s\n", printable(m).c_str());
  const bool codec = g_summarizer != nullptr;
  std::printf("%7s %7s %10s %9s %6s %11s %12s", "segment", "number", "offset", "bytes", "frames", "first_frame",
              "first_time_s");
  if (codec) std::printf(" %12s %10s", "key_vertices", "key_faces");
  std::printf("  checksum\n");
  size_t bad = 0;
  for (size_t i = 0; i < rows.size(); ++i) {
    const IndexEntry& e = rows[i].entry;
    std::printf("%7zu %7llu %10llu %9llu %6u %11llu %12.3f", i, static_cast<unsigned long long>(e.number),
                static_cast<unsigned long long>(e.offset), static_cast<unsigned long long>(e.size), e.frame_count,
                static_cast<unsigned long long>(e.first_frame), seconds(h, e.first_timestamp));
    if (codec && rows[i].summary)
      std::printf(" %12llu %10llu", static_cast<unsigned long long>(rows[i].summary->key_vertices),
                  static_cast<unsigned long long>(rows[i].summary->key_faces));
    else if (codec)
      std::printf(" %12s %10s", "-", "-");
    std::printf("  %s\n", rows[i].status.ok() ? "ok" : printable(rows[i].status.message()).c_str());
    bad += !rows[i].status.ok();
  }
  std::printf("total: %zu segments, %llu frames", rows.size(), static_cast<unsigned long long>(r.total_frames()));
  if (!rows.empty() && rows.back().status.ok())
    std::printf(", %.3f-%.3f s", seconds(h, rows.front().entry.first_timestamp),
                seconds(h, rows.back().last_timestamp));
  // The segments' checks; anything else wrong (metadata, index, tail) is a
  // problem line below, which the total must not contradict.
  // (A segment whose chunk was skipped is not a row: it is only a problem.)
  std::string verdict = bad == 0 ? "" : std::to_string(bad) + " segment(s) fail their checks (see above)";
  if (!r.problems().empty())
    verdict += (verdict.empty() ? "" : "; ") + std::to_string(r.problems().size()) + " problem(s) below";
  std::printf("; %s\n", verdict.empty() ? "checksums ok" : verdict.c_str());
  for (const ChunkProblem& p : r.problems()) std::printf("problem: %s\n", printable(p.message).c_str());
}

int run_info(const InfoOptions& o) {
  auto reader = UltReader::open_file(o.input);
  if (!reader.ok()) return report(about_file(o.input, reader.status()));
  const std::vector<SegmentRow> rows = read_rows(**reader);
  if (o.json)
    // ASCII only, bytes that are not UTF-8 replaced: metadata is a file's
    // bytes (QA: dump threw on invalid UTF-8 and the process aborted).
    std::printf("%s\n", to_json(o, **reader, rows).dump(1, ' ', true, nlohmann::json::error_handler_t::replace).c_str());
  else
    print_text(o, **reader, rows);
  return 0;
}

}  // namespace

void register_info(CLI::App& root, int& exit_code) {
  auto o = std::make_shared<InfoOptions>();
  CLI::App* c = root.add_subcommand("info", "Header, segments and checksum status of a .ult file");
  c->add_option("FILE", o->input, ".ult file")->required()->check(a_path());
  c->add_flag("--json", o->json, "Print JSON instead of a table");
  c->callback([o, &exit_code] { exit_code = run_info(*o); });
}

}  // namespace ultron::cli
