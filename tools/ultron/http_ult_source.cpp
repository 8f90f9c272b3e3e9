#include "http_ult_source.h"

#include <vector>

#include "http_client.h"
#include "index_json_table.h"
#include "ultron/container.h"

namespace ultron::cli {
namespace {

constexpr size_t kMaxIndexJson = 64u << 20;

// One response body, as it comes.
class BodySource : public HttpUltSource {
 public:
  explicit BodySource(std::unique_ptr<HttpGet> get) : get_(std::move(get)) {}
  Result<size_t> read(uint8_t* dst, size_t capacity) override {
    ULTRON_ASSIGN_OR_RETURN(const size_t n, get_->read(dst, capacity));
    last_at_ = read_;
    read_ += n;
    return n;
  }
  std::string name() const override { return get_->what(); }
  uint64_t last_read_offset() const override { return last_at_; }
  bool ends_with_footer() const override { return true; }

 private:
  std::unique_ptr<HttpGet> get_;
  uint64_t read_ = 0, last_at_ = 0;
};

// Byte ranges of one file, fetched one after the other; each must come back
// as exactly that range (206 with its Content-Range).
class RangesSource : public HttpUltSource {
 public:
  struct Part {
    uint64_t first = 0, length = 0;
  };
  RangesSource(HttpUrl url, std::vector<Part> parts, double timeout_s)
      : url_(std::move(url)), parts_(std::move(parts)), timeout_s_(timeout_s) {}

  Result<size_t> read(uint8_t* dst, size_t capacity) override {
    while (next_ < parts_.size() || get_) {
      if (!get_) ULTRON_RETURN_IF_ERROR(open_part());
      ULTRON_ASSIGN_OR_RETURN(const size_t n, get_->read(dst, capacity));
      got_ += n;
      if (got_ > parts_[next_ - 1].length) return corrupt(url_.text() + ": the server sent more than the range asked");
      if (n > 0) {
        last_at_ = parts_[next_ - 1].first + got_ - n;
        return n;
      }
      if (got_ != parts_[next_ - 1].length) return truncated(url_.text() + ": a range ended early");
      get_.reset();
    }
    return size_t{0};
  }
  std::string name() const override { return url_.text(); }
  uint64_t last_read_offset() const override { return last_at_; }
  bool ends_with_footer() const override { return false; }

 private:
  Status open_part() {
    const Part& p = parts_[next_++];
    const std::string range = std::to_string(p.first) + "-" + std::to_string(p.first + p.length - 1);
    ULTRON_ASSIGN_OR_RETURN(get_, HttpGet::open(url_, "bytes=" + range, timeout_s_));
    const std::string* cr = get_->header("content-range");
    if (get_->status() != 206 || !cr || cr->rfind("bytes " + range + "/", 0) != 0)
      return corrupt(url_.text() + ": asked for bytes " + range + ", got status " + std::to_string(get_->status()) +
                     (cr ? " with Content-Range " + *cr : ""));
    got_ = 0;
    return ok_status();
  }

  HttpUrl url_;
  std::vector<Part> parts_;
  double timeout_s_;
  size_t next_ = 0;
  uint64_t got_ = 0, last_at_ = 0;
  std::unique_ptr<HttpGet> get_;
};

// From ultron-server's index.json; nullopt when the server has none (a static server).
std::optional<SeekTable> fetch_index_json(const HttpUrl& url, double timeout_s) {
  HttpUrl u = url;
  u.path = url.path_only() + "/index.json";
  Result<std::unique_ptr<HttpGet>> g = HttpGet::open(u, "", timeout_s);
  if (!g.ok() || (*g)->status() != 200) return std::nullopt;
  Result<std::vector<uint8_t>> body = (*g)->read_all(kMaxIndexJson);
  if (!body.ok()) return std::nullopt;
  return parse_index_json(*body);
}

// "bytes A-B/TOTAL" → TOTAL.
std::optional<uint64_t> total_of(const std::string* content_range) {
  if (!content_range) return std::nullopt;
  const size_t slash = content_range->rfind('/');
  if (slash == std::string::npos || slash + 1 >= content_range->size()) return std::nullopt;
  const std::string t = content_range->substr(slash + 1);
  if (t.find_first_not_of("0123456789") != std::string::npos || t.size() > 19) return std::nullopt;
  return std::stoull(t);
}

Result<std::vector<uint8_t>> fetch_range(const HttpUrl& url, const std::string& range, double timeout_s,
                                         std::optional<uint64_t>* total) {
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<HttpGet> g, HttpGet::open(url, "bytes=" + range, timeout_s));
  if (g->status() != 206) return unsupported(url.text() + ": no range support (status " + std::to_string(g->status()) + ")");
  if (total) *total = total_of(g->header("content-range"));
  return g->read_all(kMaxIndexJson);
}

// The footer, then the index, by range requests (any static server). An
// unsupported or corrupt result means: no usable index (live, or no ranges).
Result<SeekTable> fetch_footer_and_index(const HttpUrl& url, double timeout_s) {
  std::optional<uint64_t> total;
  ULTRON_ASSIGN_OR_RETURN(const std::vector<uint8_t> foot,
                          fetch_range(url, "-" + std::to_string(kUltFooterSize), timeout_s, &total));
  if (!total) return unsupported(url.text() + ": no total size in the Content-Range");
  if (*total < kUltFooterSize) return corrupt(url.text() + ": " + std::to_string(*total) + " bytes, too short for a .ult");
  ULTRON_ASSIGN_OR_RETURN(const uint64_t index_at, parse_footer(foot.data(), foot.size()));
  if (index_at >= *total - kUltFooterSize) return corrupt(url.text() + ": the footer points past the file");
  ULTRON_ASSIGN_OR_RETURN(
      const std::vector<uint8_t> index,
      fetch_range(url, std::to_string(index_at) + "-" + std::to_string(*total - kUltFooterSize - 1), timeout_s, nullptr));
  SeekTable t;
  ULTRON_ASSIGN_OR_RETURN(t.segments, parse_index_chunk(index.data(), index.size(), index_at));
  t.prefix_size = t.segments.empty() ? index_at : t.segments.front().offset;
  return t;
}

std::unique_ptr<HttpUltSource> ranges_for(const HttpUrl& url, const SeekTable& t, const HttpUltSelection& sel) {
  std::vector<RangesSource::Part> parts{{0, t.prefix_size}};
  size_t a = 0;
  while (a < t.segments.size() && t.segments[a].number < sel.first_segment) ++a;
  size_t b = a;
  while (b < t.segments.size() && (!sel.last_segment || t.segments[b].number <= *sel.last_segment)) ++b;
  if (b > a) {
    const uint64_t first = t.segments[a].offset;
    parts.push_back({first, t.segments[b - 1].offset + t.segments[b - 1].size - first});
  }
  return std::make_unique<RangesSource>(url, std::move(parts), sel.timeout_s);
}

Result<std::unique_ptr<HttpUltSource>> whole(const HttpUrl& url, double timeout_s) {
  ULTRON_ASSIGN_OR_RETURN(std::unique_ptr<HttpGet> g, HttpGet::open(url, "", timeout_s));
  // (Not io_error: errno is whatever an earlier call left, not this answer.)
  if (g->status() != 200) return Status(ErrorCode::kIoError, url.text() + ": HTTP status " + std::to_string(g->status()));
  return std::unique_ptr<HttpUltSource>(std::make_unique<BodySource>(std::move(g)));
}

// The URL asks ultron-server for a splice (?from_segment=N, ?segments=A:B):
// a resource of its own, whose bytes no index.json or footer of the file
// describes and which the server sends whole, ignoring Range (QA: seeking
// in one fetched the file's index, then got 200 to its first range).
bool names_a_splice(const HttpUrl& url) {
  const size_t q = url.path.find('?');
  if (q == std::string::npos) return false;
  const std::string query = "&" + url.path.substr(q + 1);
  return query.find("&from_segment=") != std::string::npos || query.find("&segments=") != std::string::npos;
}

}  // namespace

Result<std::unique_ptr<HttpUltSource>> open_http_ult(const std::string& text, const HttpUltSelection& sel,
                                                  std::string* how) {
  ULTRON_ASSIGN_OR_RETURN(const HttpUrl url, parse_http_url(text));
  if (sel.first_segment == 0 && !sel.last_segment) {
    *how = "the whole stream";
    return whole(url, sel.timeout_s);
  }
  if (names_a_splice(url)) {
    *how = "the server's splice the URL asks for, the segments selected as they come";
    return whole(url, sel.timeout_s);
  }
  if (std::optional<SeekTable> t = fetch_index_json(url, sel.timeout_s)) {
    if (t->closed) {
      *how = "index.json, then range requests";
      return ranges_for(url, *t, sel);
    }
    // Live: the server splices, and goes on as segments are appended.
    HttpUrl u = url;
    // (from_segment=N rather than segments=N:, whose colon before a message's
    // own ": " read as "N::".)
    u.path = url.path_only() + (sel.last_segment ? "?segments=" + std::to_string(sel.first_segment) + ":" +
                                                       std::to_string(*sel.last_segment)
                                                 : "?from_segment=" + std::to_string(sel.first_segment));
    *how = "the server's splice of a live file";
    return whole(u, sel.timeout_s);
  }
  Result<SeekTable> t = fetch_footer_and_index(url, sel.timeout_s);
  if (t.ok()) {
    *how = "footer and index by range requests, then range requests";
    return ranges_for(url, *t, sel);
  }
  if (t.status().code() == ErrorCode::kIoError) return t.status();  // the server is not there: say so
  *how = "the whole file (" + t.status().message() + ")";
  return whole(url, sel.timeout_s);
}

}  // namespace ultron::cli
