#include <deque>

#include "ultron/decoder.h"

namespace ultron {

struct StreamingDecoder::Impl {
  DecoderOptions options;
  Demuxer demuxer;
  std::optional<StreamHeader> header;
  std::deque<DecodedFrame> ready;
  std::vector<Status> problems;
  uint64_t decoded = 0;
  bool ended = false;

  explicit Impl(DecoderOptions o) : options(o), demuxer(o.container) {}

  Status drain() {
    while (auto event = demuxer.next()) {
      switch (event->kind) {
        case Demuxer::Event::Kind::kHeader:
          if (event->header.codec_id != kSegmentCodecId)
            return unsupported("segments use codec " + fourcc_name(event->header.codec_id) + ", this decoder reads USC1");
          header = event->header;
          ended = false;  // a chained stream: its own footer ends it
          break;
        case Demuxer::Event::Kind::kSegment: {
          if (!header) return corrupt("segment before the stream header");
          if (event->segment.info.number < options.from_segment) break;
          auto frames = decode_packet(*header, event->segment, options.segment);
          if (!frames.ok()) {
            problems.push_back(frames.status());
            break;
          }
          ++decoded;
          for (DecodedFrame& f : *frames) ready.push_back(std::move(f));
          break;
        }
        case Demuxer::Event::Kind::kError:
          problems.push_back(event->error);
          break;
        case Demuxer::Event::Kind::kEnd:
          ended = true;
          break;
        default:
          break;
      }
    }
    return ok_status();
  }
};

StreamingDecoder::StreamingDecoder(DecoderOptions options) : impl_(std::make_unique<Impl>(options)) {}
StreamingDecoder::~StreamingDecoder() = default;

Status StreamingDecoder::feed(const uint8_t* data, size_t size) {
  const Status fed = impl_->demuxer.feed(data, size);
  // The segments that were complete before a fatal error are still decoded.
  ULTRON_RETURN_IF_ERROR(impl_->drain());
  return fed;
}

Status StreamingDecoder::finish() {
  Status end = impl_->demuxer.finish();
  ULTRON_RETURN_IF_ERROR(impl_->drain());
  return end;
}

std::optional<DecodedFrame> StreamingDecoder::next_frame() {
  if (impl_->ready.empty()) return std::nullopt;
  DecodedFrame f = std::move(impl_->ready.front());
  impl_->ready.pop_front();
  return f;
}

std::vector<Status> StreamingDecoder::take_problems() {
  std::vector<Status> out;
  out.swap(impl_->problems);
  return out;
}

void StreamingDecoder::seek(uint64_t segment) {
  impl_->options.from_segment = segment;
  while (!impl_->ready.empty() && impl_->ready.front().segment < segment) impl_->ready.pop_front();
}

void StreamingDecoder::set_source_offset(uint64_t offset) { impl_->demuxer.set_source_offset(offset); }

const StreamHeader* StreamingDecoder::header() const { return impl_->header ? &*impl_->header : nullptr; }
uint64_t StreamingDecoder::segments_decoded() const { return impl_->decoded; }
bool StreamingDecoder::ended() const { return impl_->ended; }

}  // namespace ultron
