#include "body_source.h"

namespace ultron::server {
namespace {

class FixedBody : public BodySource {
 public:
  explicit FixedBody(std::deque<BodyPiece> pieces) : pieces_(std::move(pieces)) {}
  Pull pull(std::deque<BodyPiece>& out, std::string*) override {
    if (pieces_.empty()) return Pull::kEnd;
    for (BodyPiece& p : pieces_) out.push_back(std::move(p));
    pieces_.clear();
    return Pull::kPieces;
  }

 private:
  std::deque<BodyPiece> pieces_;
};

// Shared by the live bodies: the file's state now, and whether waiting for more is over.
struct LiveView {
  const UltReader* reader = nullptr;
  bool closed = false;  // the writer added the footer
  bool over = false;    // closed, stalled, or the server is stopping
};

// `generation`: the reader's when the body began (set by the first look).
BodySource::Pull look(ServedFile& file, const LiveContext& ctx, uint64_t known_size, std::optional<uint64_t>* generation,
                      LiveView* v, std::string* why) {
  Result<const UltReader*> r = file.container();
  // (is_live() may refresh the reader again: everything below comes after it.)
  const bool stalled = r.ok() && !file.is_live(ctx.live_timeout_s);
  if (!r.ok()) {
    // A file being rewritten may not even be a .ult for a moment.
    *why = *generation ? file.name() + " changed while it was being sent: " + r.status().message()
                       : r.status().message();
    return BodySource::Pull::kFail;
  }
  v->reader = *r;
  if (v->reader->size() < known_size) {
    *why = file.name() + " shrank while it was being sent";
    return BodySource::Pull::kFail;
  }
  // The reader started over: the offsets sent so far were into other bytes.
  if (!*generation) *generation = v->reader->generation();
  if (v->reader->generation() != **generation) {
    *why = file.name() + " was rewritten while it was being sent";
    return BodySource::Pull::kFail;
  }
  v->closed = v->reader->has_footer();
  v->over = v->closed || (ctx.stopping && *ctx.stopping) || stalled;
  return BodySource::Pull::kPieces;
}

class LiveFileBody : public BodySource {
 public:
  LiveFileBody(std::shared_ptr<ServedFile> file, uint64_t from, LiveContext ctx)
      : file_(std::move(file)), sent_(from), ctx_(ctx) {}
  Pull pull(std::deque<BodyPiece>& out, std::string* why) override {
    LiveView v;
    if (look(*file_, ctx_, sent_, &generation_, &v, why) == Pull::kFail) return Pull::kFail;
    const uint64_t end = v.closed ? v.reader->size() : v.reader->data_end();
    if (end > sent_) {
      out.push_back(BodyPiece::range(sent_, end - sent_));
      sent_ = end;
      return Pull::kPieces;
    }
    if (!v.over) return Pull::kWait;
    // The file is not finished: ending this body cleanly would tell the
    // client it has the whole file. (A splice can end cleanly: it adds its
    // own index and footer.)
    if (!v.closed && ctx_.stopping && *ctx_.stopping) {
      *why = "the server stopped before the writer closed " + file_->name();
      return Pull::kFail;
    }
    return Pull::kEnd;
  }

 private:
  std::shared_ptr<ServedFile> file_;
  uint64_t sent_;
  LiveContext ctx_;
  std::optional<uint64_t> generation_;
};

class SpliceBody : public BodySource {
 public:
  SpliceBody(std::shared_ptr<ServedFile> file, std::vector<uint8_t> prefix, SegmentSpan span, LiveContext ctx)
      : file_(std::move(file)), prefix_(std::move(prefix)), span_(span), ctx_(ctx), splice_(prefix_.size()) {}

  Pull pull(std::deque<BodyPiece>& out, std::string* why) override {
    if (done_) return Pull::kEnd;
    const size_t before = out.size();
    if (!prefix_sent_) {
      out.push_back(BodyPiece::memory(std::move(prefix_)));
      prefix_sent_ = true;
    }
    LiveView v;
    if (look(*file_, ctx_, source_end_, &generation_, &v, why) == Pull::kFail) return Pull::kFail;
    const std::vector<IndexEntry>& segments = v.reader->segments();
    const Positions p = positions_of(segments, SegmentSpan{next_, span_.last});
    bool gap = false;
    for (size_t i = p.first; i < p.end; ++i) {
      Result<IndexEntry> added = splice_.add(segments[i]);
      if (!added.ok()) {  // a damaged segment was skipped: end before it
        *why = added.status().message();
        gap = true;
        break;
      }
      out.push_back(BodyPiece::range(segments[i].offset, segments[i].size, true));
      next_ = segments[i].number + 1;
      source_end_ = segments[i].offset + segments[i].size;
    }
    const bool last_sent = span_.last && next_ > *span_.last;
    if (last_sent || v.over || gap) {
      out.push_back(BodyPiece::memory(splice_.tail()));
      done_ = true;
    }
    if (out.size() > before) return Pull::kPieces;
    return done_ ? Pull::kEnd : Pull::kWait;
  }

 private:
  std::shared_ptr<ServedFile> file_;
  std::vector<uint8_t> prefix_;
  SegmentSpan span_;
  LiveContext ctx_;
  SpliceBuilder splice_;
  uint64_t next_ = span_.first;
  uint64_t source_end_ = 0;  // end of the last segment sent, in the file
  std::optional<uint64_t> generation_;
  bool prefix_sent_ = false;
  bool done_ = false;
};

}  // namespace

std::unique_ptr<BodySource> fixed_body(std::deque<BodyPiece> pieces) {
  return std::make_unique<FixedBody>(std::move(pieces));
}

std::unique_ptr<BodySource> live_file_body(std::shared_ptr<ServedFile> file, uint64_t from, LiveContext ctx) {
  return std::make_unique<LiveFileBody>(std::move(file), from, ctx);
}

std::unique_ptr<BodySource> splice_body(std::shared_ptr<ServedFile> file, std::vector<uint8_t> prefix,
                                        SegmentSpan span, LiveContext ctx) {
  return std::make_unique<SpliceBody>(std::move(file), std::move(prefix), span, ctx);
}

}  // namespace ultron::server
