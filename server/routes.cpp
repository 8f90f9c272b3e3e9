#include "routes.h"

#include "index_json.h"
#include "range.h"
#include "request_target.h"

namespace ultron::server {
namespace {

constexpr const char* kUltType = "application/octet-stream";

std::deque<BodyPiece> one_piece(BodyPiece p) {
  std::deque<BodyPiece> d;
  d.push_back(std::move(p));
  return d;
}

ResponsePlan memory_response(int status, std::string content_type, std::string body, bool keep_alive) {
  ResponsePlan plan;
  plan.head.status = status;
  plan.head.keep_alive = keep_alive;
  plan.head.add("Content-Type", std::move(content_type));
  plan.head.content_length = body.size();
  plan.body = fixed_body(one_piece(BodyPiece::memory(std::vector<uint8_t>(body.begin(), body.end()))));
  return plan;
}

void add_validators(ResponseHead& h, const FileStat& st) {
  h.add("ETag", etag_of(st));
  h.add("Last-Modified", http_date(seconds_of(st)));
}

bool etag_listed(const std::string& header, const std::string& etag) {
  if (header.find('*') != std::string::npos) return true;
  // A list of strong or weak tags; compared weakly, as If-None-Match requires.
  return header.find(etag) != std::string::npos;
}

// A live file's growing bytes, or the file (or one range of it) as it is now.
ResponsePlan file_response(const HttpRequest& req, std::shared_ptr<ServedFile> file, const FileStat& st,
                           const LiveContext& live) {
  ResponsePlan plan;
  plan.head.keep_alive = req.keep_alive;
  plan.head.add("Content-Type", kUltType);
  const std::string* range_header = req.header("range");
  if (file->is_live(live.live_timeout_s) && !range_header) {
    plan.head.add("Cache-Control", "no-store");
    plan.live = true;
    plan.body = live_file_body(file, 0, live);
    plan.file = std::move(file);
    return plan;
  }
  plan.head.add("Accept-Ranges", "bytes");
  add_validators(plan.head, st);
  const std::string etag = etag_of(st);
  if (const std::string* inm = req.header("if-none-match"); inm && etag_listed(*inm, etag)) {
    plan.head.status = 304;
    plan.head.content_length.reset();
    return plan;
  }
  RangeRequest range;
  if (range_header) {
    range = parse_range(*range_header, st.size);
    // If-Range: the range only applies to the representation the client has.
    const std::string* if_range = req.header("if-range");
    if (if_range && *if_range != etag && *if_range != http_date(seconds_of(st))) range = RangeRequest{};
  }
  uint64_t first = 0, length = st.size;
  if (range.kind == RangeRequest::Kind::kUnsatisfiable) {
    ResponsePlan e = memory_response(416, "text/plain", error_body(416, "the file has " + std::to_string(st.size) +
                                                                        " bytes"),
                                     req.keep_alive);
    e.head.add("Content-Range", "bytes */" + std::to_string(st.size));
    add_validators(e.head, st);
    return e;
  }
  if (range.kind == RangeRequest::Kind::kSatisfiable) {
    plan.head.status = 206;
    first = range.first;
    length = range.length();
    plan.head.add("Content-Range", "bytes " + std::to_string(range.first) + "-" + std::to_string(range.last) + "/" +
                                       std::to_string(st.size));
  }
  plan.head.content_length = length;
  if (length > 0) plan.body = fixed_body(one_piece(BodyPiece::range(first, length)));
  plan.file = std::move(file);
  return plan;
}

ResponsePlan index_response(const HttpRequest& req, ServedFile& file, const UltReader& r, const LiveContext& live) {
  IndexView v;
  v.name = file.name();
  v.bytes = r.size();
  v.closed = r.has_footer();
  v.live = file.is_live(live.live_timeout_s);
  v.timebase_num = r.header().timebase_num;
  v.timebase_den = r.header().timebase_den;
  v.prefix_size = r.segments().empty() ? r.data_end() : r.segments().front().offset;
  v.segments = &r.segments();
  ResponsePlan plan = memory_response(200, "application/json", render_index_json(v), req.keep_alive);
  plan.head.add("Cache-Control", "no-cache");
  return plan;
}

ResponsePlan splice_response(const HttpRequest& req, std::shared_ptr<ServedFile> file, const UltReader& r,
                             const FileStat& st, const SegmentSelection& sel, const LiveContext& live) {
  const bool is_live = file->is_live(live.live_timeout_s);
  Result<SegmentSpan> span = resolve_selection(r.segments(), sel, is_live);
  if (!span.ok()) return error_response(404, span.status().message(), req.keep_alive);
  Result<std::vector<uint8_t>> prefix = r.read_prefix();
  if (!prefix.ok()) return error_response(422, prefix.status().message(), req.keep_alive);
  ResponsePlan plan;
  plan.head.keep_alive = req.keep_alive;
  plan.head.add("Content-Type", kUltType);
  if (is_live) {
    plan.head.add("Cache-Control", "no-store");
    plan.live = true;
  } else {
    // The length is known: the prefix, the segments, a new index and footer.
    SpliceBuilder b(prefix->size());
    const Positions p = positions_of(r.segments(), *span);
    for (size_t i = p.first; i < p.end; ++i) {
      Result<IndexEntry> e = b.add(r.segments()[i]);
      if (!e.ok()) return error_response(422, e.status().message(), req.keep_alive);
    }
    plan.head.content_length = b.total_size();
    const std::string file_etag = etag_of(st);
    const std::string etag = file_etag.substr(0, file_etag.size() - 1) + "-s" + std::to_string(span->first) + "-" +
                             std::to_string(r.segments()[p.end - 1].number) + "\"";
    plan.head.add("ETag", etag);
    plan.head.add("Last-Modified", http_date(seconds_of(st)));
    // The tag it sends is honoured as the file's is (QA: 200 every time).
    if (const std::string* inm = req.header("if-none-match"); inm && etag_listed(*inm, etag)) {
      plan.head.status = 304;
      plan.head.content_length.reset();
      return plan;
    }
  }
  plan.body = splice_body(file, std::move(prefix).value(), *span, live);
  plan.file = std::move(file);
  return plan;
}

}  // namespace

ResponsePlan error_response(int status, const std::string& why, bool keep_alive) {
  return memory_response(status, "text/plain; charset=utf-8", error_body(status, why), keep_alive);
}

ResponsePlan route_request(const HttpRequest& req, const Catalogue& catalogue, const LiveContext& live) {
  if (!req.get_or_head) {
    ResponsePlan plan = error_response(405, req.method + " is not served here", false);
    plan.head.add("Allow", "GET, HEAD");
    return plan;
  }
  if (req.has_body) return error_response(400, "requests with a body are not accepted", false);
  Result<RequestTarget> target = parse_target(req.target);
  if (!target.ok()) return error_response(400, target.status().message(), req.keep_alive);
  std::shared_ptr<ServedFile> file = target->name_ok ? catalogue.find(target->name) : nullptr;
  if (!file) return error_response(404, "no such file", req.keep_alive);
  Result<FileStat> st = file->stat();
  if (!st.ok()) return error_response(404, "no such file", req.keep_alive);
  if (target->resource == RequestTarget::Resource::kFile && !target->selection)
    return file_response(req, std::move(file), *st, live);
  Result<const UltReader*> reader = file->container();
  if (!reader.ok()) return error_response(422, file->name() + ": " + reader.status().message(), req.keep_alive);
  if (target->resource == RequestTarget::Resource::kIndexJson) return index_response(req, *file, **reader, live);
  return splice_response(req, std::move(file), **reader, *st, *target->selection, live);
}

}  // namespace ultron::server
