// Raw bytes from a client, fed in pieces of input-chosen sizes, through what
// the server does with them (server/connection.cpp, handle_input):
// RequestParser with the default and with small limits, then for every
// request route_request (the target and its query, the catalogue lookup,
// the Range header, the response plan) against a small catalogue built once
// in a temporary directory. Besides no crash, leak or UB:
//  - a piecewise feed gives exactly the requests, answers and error of a
//    one-shot feed;
//  - small limits only cut the default run short, with 414 or 431;
//  - an error is 400, 414 or 431 with a one-line reason; a request is within
//    the limits (target, header count and bytes), its header names are
//    lowercased tokens;
//  - parse_range of every Range header, against several sizes, is within the
//    size, and agrees with a plain reading of "bytes=A-B" when it is one;
//  - a name the catalogue returns a file for is a valid name it listed, and
//    the file is one of those inside the root (never the one a symlink out
//    of the root points to);
//  - a response head is well formed (status line, one header per line, no
//    stray CR, LF or NUL); its body is the stated Content-Length, a 206's
//    Content-Range is the one byte range the body holds, and every range is
//    inside the file.
// Input: byte 0 picks the largest piece, bytes 1-2 seed the piece sizes, the
// rest is what the client sends. FUZZ_VERBOSE=1 prints each request and its
// answer.
#include <sys/stat.h>

#include <algorithm>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <limits>
#include <set>

#include "catalogue.h"
#include "fuzz_util.h"
#include "http_request.h"
#include "range.h"
#include "request_target.h"
#include "response.h"
#include "routes.h"

using namespace ultron;
using namespace ultron::server;

namespace {

// ---- the catalogue: built once; its directory is removed as soon as every
// file is open (libFuzzer leaves with _Exit, so an exit handler would not
// run), and the server serves through the open descriptors.

struct Fixture {
  std::string dir;                                  // temporary (removed once built); root/ and outside/ in it
  Catalogue catalogue;
  std::set<std::string> names;                      // what the scan listed
  std::set<std::pair<uint64_t, uint64_t>> inside;   // dev, inode of the regular files under root/
  std::pair<uint64_t, uint64_t> outside{};          // the file root/escape.ult points to
};

std::pair<uint64_t, uint64_t> inode_of(const struct stat& st) {
  return {static_cast<uint64_t>(st.st_dev), static_cast<uint64_t>(st.st_ino)};
}

void write_ult(const std::string& path, int segments, bool close) {
  auto sink = create_file_sink(path);
  FUZZ_CHECK(sink.ok());
  StreamHeader h;
  h.timebase_den = 90000;
  h.codec_id = make_fourcc('T', 'E', 'S', 'T');
  h.codec_config = {1, 2, 3};
  auto w = UltWriter::create(**sink, h);
  FUZZ_CHECK(w.ok());
  FUZZ_CHECK((*w)->write_metadata(R"({"source":"fuzz_http_request"})").ok());
  uint64_t frame = 0;
  for (int s = 0; s < segments; ++s) {
    SegmentPacket p;
    p.info.number = static_cast<uint64_t>(s);
    p.info.first_frame = frame;
    for (int f = 0; f < 2 + s; ++f) p.info.timestamps.push_back(static_cast<int64_t>(3000 * frame++));
    p.payload.assign(40 + 17 * static_cast<size_t>(s), static_cast<uint8_t>(s + 1));
    FUZZ_CHECK((*w)->write_segment(p).ok());
  }
  if (close) FUZZ_CHECK((*w)->close().ok());
}

void write_text(const std::string& path, const std::string& text) {
  std::ofstream(path, std::ios::binary) << text;
}

Fixture* the_fixture = nullptr;  // never freed: it lives as long as the process

Fixture& fixture() {
  if (the_fixture) return *the_fixture;
  {
    auto* x = new Fixture;
    const char* tmp = std::getenv("TMPDIR");
    std::string templ = std::string(tmp && *tmp ? tmp : "/tmp") + "/ultron-fuzz-http-XXXXXX";
    FUZZ_CHECK(::mkdtemp(templ.data()) != nullptr, templ);
    x->dir = templ;
    const std::string root = x->dir + "/root";
    std::filesystem::create_directories(root + "/sub/deep");
    std::filesystem::create_directories(x->dir + "/outside");
    write_ult(root + "/a.ult", 3, true);
    write_ult(root + "/sub/b.ult", 1, true);
    write_ult(root + "/sub/deep/c.ult", 4, true);
    write_ult(root + "/open.ult", 2, false);  // no footer: a crashed writer's file (never live here)
    write_text(root + "/raw.ult", std::string(1000, 'r'));  // not a container
    write_text(root + "/empty.ult", "");
    write_text(root + "/.hidden.ult", "hidden");
    write_text(root + "/notes.txt", "notes");
    write_ult(x->dir + "/outside/secret.ult", 2, true);
    std::filesystem::create_symlink("a.ult", root + "/alias.ult");
    std::filesystem::create_symlink("../outside/secret.ult", root + "/escape.ult");
    std::filesystem::create_symlink("../outside", root + "/linked");
    for (const char* leaf : {"a.ult", "sub/b.ult", "sub/deep/c.ult", "open.ult", "raw.ult", "empty.ult"}) {
      struct stat st;
      FUZZ_CHECK(::stat((root + "/" + leaf).c_str(), &st) == 0);
      x->inside.insert(inode_of(st));
    }
    struct stat st;
    FUZZ_CHECK(::stat((x->dir + "/outside/secret.ult").c_str(), &st) == 0);
    x->outside = inode_of(st);
    auto scan = scan_catalogue(root);
    FUZZ_CHECK(scan.ok(), scan.status().message());
    x->catalogue.update(std::move(scan).value());
    for (const std::string& n : x->catalogue.names()) x->names.insert(n);
    const std::set<std::string> want = {"a.ult", "alias.ult", "empty.ult", "open.ult", "raw.ult", "sub/b.ult",
                                        "sub/deep/c.ult"};
    FUZZ_CHECK(x->names == want, "the catalogue is not the one the fixture made");
    for (const std::string& n : x->names) FUZZ_CHECK(x->catalogue.find(n)->stat().ok(), n);  // opens it
    std::error_code ec;
    std::filesystem::remove_all(x->dir, ec);
    the_fixture = x;
  }
  return *the_fixture;
}

// ---- checks of the pure parts.

// Not is_valid_name: what a name must never be, written independently.
bool escapes(const std::string& name) {
  if (name.empty() || name.front() == '/' || name.find('\0') != std::string::npos ||
      name.find('\\') != std::string::npos)
    return true;
  size_t start = 0;
  while (true) {
    const size_t slash = name.find('/', start);
    const std::string c = name.substr(start, slash == std::string::npos ? std::string::npos : slash - start);
    if (c.empty() || c == "." || c == ".." || c.front() == '.') return true;
    if (slash == std::string::npos) return false;
    start = slash + 1;
  }
}

bool all_digits(const std::string& s) {
  return std::all_of(s.begin(), s.end(), [](char c) { return c >= '0' && c <= '9'; });
}

// "bytes=A-B" exactly (no spaces, at most 18 digits each): what it must give.
bool plain_range(const std::string& v, uint64_t size, RangeRequest* want) {
  if (v.compare(0, 6, "bytes=") != 0) return false;
  const size_t dash = v.find('-', 6);
  if (dash == std::string::npos) return false;
  const std::string a = v.substr(6, dash - 6), b = v.substr(dash + 1);
  if (!all_digits(a) || !all_digits(b) || a.size() > 18 || b.size() > 18) return false;
  using K = RangeRequest::Kind;
  *want = RangeRequest{};
  if (a.empty() && b.empty()) return true;
  if (a.empty()) {
    const uint64_t n = std::stoull(b);
    if (n == 0 || size == 0) {
      want->kind = K::kUnsatisfiable;
    } else {
      *want = {K::kSatisfiable, size - std::min(n, size), size - 1};
    }
    return true;
  }
  const uint64_t first = std::stoull(a);
  const uint64_t last = b.empty() ? std::numeric_limits<uint64_t>::max() : std::stoull(b);
  if (last < first) return true;
  if (first >= size) {
    want->kind = K::kUnsatisfiable;
  } else {
    *want = {K::kSatisfiable, first, std::min(last, size - 1)};
  }
  return true;
}

void check_range_header(const std::string& value) {
  static const uint64_t kSizes[] = {0, 1, 5, 4096, uint64_t{1} << 40, std::numeric_limits<uint64_t>::max()};
  for (uint64_t size : kSizes) {
    const RangeRequest r = parse_range(value, size);
    if (r.kind == RangeRequest::Kind::kSatisfiable) {
      FUZZ_CHECK(r.first <= r.last && r.last < size, "a range outside the file: " + value);
      FUZZ_CHECK(r.length() >= 1 && r.length() <= size);
    }
    RangeRequest want;
    if (plain_range(value, size, &want))
      FUZZ_CHECK(r.kind == want.kind && (r.kind != RangeRequest::Kind::kSatisfiable ||
                                         (r.first == want.first && r.last == want.last)),
                 value + " against " + std::to_string(size));
  }
}

// tchar (RFC 9110 §5.6.2), lowercased.
bool is_lower_token_char(char c) {
  return (c >= '0' && c <= '9') || (c >= 'a' && c <= 'z') || (c != 0 && std::strchr("!#$%&'*+-.^_`|~", c) != nullptr);
}

void check_request(const HttpRequest& req, const RequestLimits& lim) {
  FUZZ_CHECK(req.target.size() <= lim.max_target);
  FUZZ_CHECK(req.headers.size() <= lim.max_headers);
  size_t bytes = 0;
  for (const auto& [name, value] : req.headers) {
    bytes += name.size() + value.size();
    FUZZ_CHECK(!name.empty() && std::all_of(name.begin(), name.end(), is_lower_token_char), "header name " + name);
  }
  FUZZ_CHECK(bytes <= lim.max_header_bytes);
  FUZZ_CHECK(req.get_or_head == (req.method == "GET" || req.method == "HEAD"), req.method);
  FUZZ_CHECK(req.head == (req.method == "HEAD"));
  FUZZ_CHECK(req.http_minor >= 0 && req.http_minor <= 9);
  if (!req.get_or_head || req.has_body) FUZZ_CHECK(!req.keep_alive, "a request whose body is never read keeps alive");
}

// The target and the catalogue lookup, as route_request does them, and
// directly with whatever name the target decodes to.
void check_target(const std::string& target) {
  Result<RequestTarget> t = parse_target(target);
  if (!t.ok()) {
    fuzz::check_error(t.status());
    return;
  }
  if (t->name_ok) FUZZ_CHECK(!escapes(t->name), "a name that escapes passed: " + t->name);
  if (t->selection && t->selection->last) FUZZ_CHECK(t->selection->first <= *t->selection->last);
  if (t->selection && t->selection->latest) FUZZ_CHECK(!t->selection->last);
  Fixture& f = fixture();
  std::shared_ptr<ServedFile> file = f.catalogue.find(t->name);
  if (!file) {
    FUZZ_CHECK(f.names.count(t->name) == 0);
    return;
  }
  FUZZ_CHECK(t->name_ok && f.names.count(t->name) == 1 && file->name() == t->name, t->name);
  Result<FileStat> st = file->stat();
  FUZZ_CHECK(st.ok(), st.status().message());
  const std::pair<uint64_t, uint64_t> ino{st->dev, st->ino};
  FUZZ_CHECK(ino != f.outside && f.inside.count(ino) == 1, "a file outside the root for " + t->name);
}

// Status line, "Name: value" lines, an empty line; nothing else.
void check_head(const std::string& head, int status) {
  FUZZ_CHECK(head.size() >= 4 && head.compare(head.size() - 4, 4, "\r\n\r\n") == 0);
  const std::string code = " " + std::to_string(status) + " ";
  FUZZ_CHECK((head.compare(0, 8, "HTTP/1.0") == 0 || head.compare(0, 8, "HTTP/1.1") == 0) &&
                 head.compare(8, code.size(), code) == 0,
             head.substr(0, 40));
  size_t at = head.find("\r\n") + 2;
  while (at < head.size() - 2) {
    const size_t end = head.find("\r\n", at);
    const std::string h = head.substr(at, end - at);
    const size_t colon = h.find(": ");
    FUZZ_CHECK(colon != std::string::npos && colon > 0, h);
    FUZZ_CHECK(h.find_first_of(std::string("\r\n\0", 3)) == std::string::npos, "a stray byte in a header: " + h);
    at = end + 2;
  }
  FUZZ_CHECK(at == head.size() - 2);
}

const std::string* find_header(const ResponseHead& h, const std::string& name) {
  for (const auto& [n, v] : h.headers)
    if (n == name) return &v;
  return nullptr;
}

// What the server answers `req`, checked, as one line for the comparisons.
std::string answer(const HttpRequest& req) {
  static const bool kNotStopping = false;
  Fixture& f = fixture();
  check_target(req.target);
  for (const auto& [name, value] : req.headers)
    if (name == "range") check_range_header(value);

  // Live timeout 0: no file is live, so no body waits for the file to grow.
  ResponsePlan plan = route_request(req, f.catalogue, LiveContext{0, &kNotStopping});
  const int status = plan.head.status;
  static const std::set<int> kStatuses = {200, 206, 304, 400, 404, 405, 416, 422};
  FUZZ_CHECK(kStatuses.count(status) == 1, std::to_string(status));
  if (!req.get_or_head) FUZZ_CHECK(status == 405);
  if (req.get_or_head && req.has_body) FUZZ_CHECK(status == 400);
  if (!parse_target(req.target).ok() && req.get_or_head && !req.has_body) FUZZ_CHECK(status == 400);
  if (status == 200 || status == 206 || status == 304) FUZZ_CHECK(req.get_or_head && !req.has_body);

  ResponseHead head = plan.head;
  check_head(render_head(head, req.http_minor, 1700000000), status);

  uint64_t file_size = 0;
  if (plan.file) {
    Result<FileStat> st = plan.file->stat();
    FUZZ_CHECK(st.ok());
    file_size = st->size;
    FUZZ_CHECK(f.inside.count({st->dev, st->ino}) == 1, "a response from a file outside the root");
  }
  uint64_t body = 0;
  std::vector<std::pair<uint64_t, uint64_t>> ranges;
  std::string line = std::to_string(status);
  if (plan.body) {
    std::deque<BodyPiece> pieces;
    std::string why;
    for (int i = 0;; ++i) {
      FUZZ_CHECK(i < 1000, "a body that does not end");
      const BodySource::Pull p = plan.body->pull(pieces, &why);
      FUZZ_CHECK(p != BodySource::Pull::kWait, "a body waits on a file that is not live");
      FUZZ_CHECK(p != BodySource::Pull::kFail, why);
      if (p == BodySource::Pull::kEnd) break;
    }
    for (const BodyPiece& p : pieces) {
      if (p.length == 0) {
        body += p.bytes.size();
        line += " m" + std::to_string(fuzz::hash_bytes(p.bytes.data(), p.bytes.size()));
        continue;
      }
      FUZZ_CHECK(plan.file && p.bytes.empty());
      FUZZ_CHECK(p.offset < file_size && p.length <= file_size - p.offset, "a body range outside the file");
      body += p.length;
      ranges.emplace_back(p.offset, p.length);
      line += " r" + std::to_string(p.offset) + "+" + std::to_string(p.length);
    }
  }
  if (plan.head.content_length) {
    FUZZ_CHECK(status != 304);
    FUZZ_CHECK(body == *plan.head.content_length, std::to_string(body) + " bytes, Content-Length " +
                                                      std::to_string(*plan.head.content_length));
    line += " cl" + std::to_string(*plan.head.content_length);
  }
  const std::string* cr = find_header(plan.head, "Content-Range");
  if (status == 206) {
    FUZZ_CHECK(cr && ranges.size() == 1);
    const std::string want = "bytes " + std::to_string(ranges[0].first) + "-" +
                             std::to_string(ranges[0].first + ranges[0].second - 1) + "/" + std::to_string(file_size);
    FUZZ_CHECK(*cr == want, *cr + " vs " + want);
    FUZZ_CHECK(req.header("range") != nullptr);
  } else if (status == 416) {
    FUZZ_CHECK(cr && cr->compare(0, 8, "bytes */") == 0 && req.header("range") != nullptr);
  } else {
    FUZZ_CHECK(!cr);
  }
  if (cr) line += " " + *cr;
  return line;
}

std::string describe(const HttpRequest& r) {
  std::string s = r.method + " " + r.target + " 1." + std::to_string(r.http_minor) + (r.keep_alive ? " ka" : " close") +
                  (r.has_body ? " body" : "");
  for (const auto& [name, value] : r.headers) s += " [" + name + "=" + value + "]";
  return s;
}

// ---- the connection's loop over the parser.

struct Run {
  std::vector<std::string> requests;  // each request and its answer
  int error_status = 0;
  std::string error;
  bool closed = false;   // after a request that does not keep the connection
  bool started = false;  // a request is under way at the end (the header timeout runs)
};

Run serve(const uint8_t* data, size_t size, const RequestLimits& limits, size_t max_piece, uint64_t seed) {
  RequestParser parser(limits);
  fuzz::Rng rng(seed);
  Run run;
  std::string input;
  for (size_t pos = 0; pos < size && !run.closed && run.error_status == 0;) {
    // max_piece 0: the whole input in one call (the reference run).
    const size_t n = max_piece == 0 ? size - pos : std::min(size - pos, 1 + rng.below(max_piece));
    input.append(reinterpret_cast<const char*>(data) + pos, n);
    pos += n;
    while (!input.empty()) {
      const size_t before = input.size();
      const RequestParser::Outcome out = parser.feed(input.data(), input.size());
      FUZZ_CHECK(out.consumed <= before);
      input.erase(0, out.consumed);
      if (out.state == RequestParser::State::kNeedMore) {
        FUZZ_CHECK(input.empty(), "bytes left unparsed while the parser needs more");
        break;
      }
      if (out.state == RequestParser::State::kError) {
        FUZZ_CHECK(out.error_status == 400 || out.error_status == 414 || out.error_status == 431,
                   std::to_string(out.error_status));
        FUZZ_CHECK(!out.error.empty() && out.error.find('\n') == std::string::npos, out.error);
        run.error_status = out.error_status;
        run.error = out.error;
        break;
      }
      FUZZ_CHECK(out.consumed > 0, "a request out of no bytes");
      const HttpRequest req = parser.take();
      check_request(req, limits);
      run.requests.push_back(describe(req) + " -> " + answer(req));
      if (!req.keep_alive) {
        run.closed = true;  // the connection answers and closes: the rest is never parsed
        break;
      }
    }
  }
  run.started = parser.started();
  return run;
}

std::string summary(const Run& r) {
  return std::to_string(r.requests.size()) + " requests, error " + std::to_string(r.error_status) + " " + r.error +
         (r.closed ? ", closed" : "") + (r.started ? ", started" : "");
}

void check_same(const Run& a, const Run& b, const char* what) {
  FUZZ_CHECK(a.error_status == b.error_status && a.error == b.error && a.closed == b.closed &&
                 a.requests.size() == b.requests.size(),
             std::string(what) + ": " + summary(a) + " vs " + summary(b));
  for (size_t i = 0; i < a.requests.size(); ++i)
    FUZZ_CHECK(a.requests[i] == b.requests[i], std::string(what) + ": request " + std::to_string(i) + ": " +
                                                   a.requests[i] + " vs " + b.requests[i]);
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const uint8_t* data, size_t size) {
  static const size_t kPieces[] = {1, 2, 3, 5, 8, 13, 31, 100, 1000, 20000};
  fixture();
  fuzz::Bytes in(data, size);
  const size_t max_piece = kPieces[in.u8() % (sizeof kPieces / sizeof kPieces[0])];
  const uint64_t seed = in.u16();
  const uint8_t* bytes = in.data();
  const size_t n = in.left();

  RequestLimits small;
  small.max_target = 64;
  small.max_header_bytes = 256;
  small.max_headers = 8;
  const RequestLimits normal;

  const Run whole = serve(bytes, n, normal, 0, 0);
  static const bool verbose = std::getenv("FUZZ_VERBOSE") != nullptr;
  if (verbose) {
    for (const std::string& r : whole.requests) std::fprintf(stderr, "  %s\n", r.c_str());
    std::fprintf(stderr, "  %s\n", summary(whole).c_str());
  }
  const Run pieces = serve(bytes, n, normal, max_piece, seed);
  check_same(whole, pieces, "pieces");
  // Where a request ends is the same however it arrived; whether the next
  // one has begun too, unless the connection stopped there.
  if (whole.error_status == 0 && !whole.closed) FUZZ_CHECK(whole.started == pieces.started);

  const Run tight = serve(bytes, n, small, 0, 0);
  const Run tight_pieces = serve(bytes, n, small, max_piece, seed);
  check_same(tight, tight_pieces, "small limits, pieces");
  // Smaller limits only refuse sooner: the same run, or a prefix of it that
  // ends in 414 or 431.
  if (tight.error_status == 414 || tight.error_status == 431) {
    FUZZ_CHECK(tight.requests.size() <= whole.requests.size());
    for (size_t i = 0; i < tight.requests.size(); ++i) FUZZ_CHECK(tight.requests[i] == whole.requests[i]);
  } else {
    check_same(tight, whole, "small limits");
  }
  return 0;
}
