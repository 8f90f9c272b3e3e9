#include <algorithm>

#include "ultron/decoder.h"

namespace ultron {

struct SegmentReader::Impl {
  DecoderOptions options;
  std::unique_ptr<UltReader> reader;
};

SegmentReader::SegmentReader() : impl_(std::make_unique<Impl>()) {}
SegmentReader::~SegmentReader() = default;

Result<std::unique_ptr<SegmentReader>> SegmentReader::open(const std::string& path, DecoderOptions options) {
  std::unique_ptr<SegmentReader> r(new SegmentReader());
  r->impl_->options = options;
  ULTRON_ASSIGN_OR_RETURN(r->impl_->reader, UltReader::open_file(path, options.container));
  const StreamHeader& h = r->impl_->reader->header();
  if (h.codec_id != kSegmentCodecId)
    return unsupported(path + ": segments use codec " + fourcc_name(h.codec_id) + ", this decoder reads USC1");
  return r;
}

const UltReader& SegmentReader::container() const { return *impl_->reader; }
size_t SegmentReader::segment_count() const { return impl_->reader->segments().size(); }

Result<std::vector<DecodedFrame>> SegmentReader::decode(size_t position) const {
  if (position >= segment_count()) return invalid_argument("no segment at position " + std::to_string(position));
  ULTRON_ASSIGN_OR_RETURN(SegmentPacket packet, impl_->reader->read_segment(position));
  return decode_packet(impl_->reader->header(), packet, impl_->options.segment);
}

std::optional<size_t> SegmentReader::find_frame(uint64_t frame) const {
  const auto& segs = impl_->reader->segments();
  auto it = std::upper_bound(segs.begin(), segs.end(), frame,
                             [](uint64_t f, const IndexEntry& e) { return f < e.first_frame; });
  if (it == segs.begin()) return std::nullopt;
  --it;
  if (frame >= it->first_frame + it->frame_count) return std::nullopt;
  return static_cast<size_t>(it - segs.begin());
}

Status SegmentReader::refresh() { return impl_->reader->refresh(); }

}  // namespace ultron
