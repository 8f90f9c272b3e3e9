// The stream header chunk, SHDR ("Stream header" in format-spec/ult.md).
#include "format.h"
#include "ultron/byte_io.h"

namespace ultron {

bool operator==(const StreamHeader& a, const StreamHeader& b) {
  return a.timebase_num == b.timebase_num && a.timebase_den == b.timebase_den && a.codec_id == b.codec_id &&
         a.codec_version == b.codec_version && a.attributes == b.attributes && a.codec_config == b.codec_config;
}

namespace ult {

Status check_reserved(const std::string& what, const char* name, uint64_t value, uint16_t file_minor) {
  if (value == 0) return ok_status();
  const std::string m = what + ": " + name + " " + std::to_string(value) + " uses reserved bits";
  if (file_minor > kVersionMinor)
    return unsupported(m + " (defined by format version 1." + std::to_string(file_minor) + ", not by this reader)");
  return corrupt(m + " (must be zero)");
}

Status check_stream_header(const StreamHeader& h, const ContainerLimits& limits) {
  if (h.timebase_num == 0 || h.timebase_den == 0)
    return invalid_argument("stream header: time base " + std::to_string(h.timebase_num) + "/" +
                            std::to_string(h.timebase_den) + " must have a non-zero numerator and denominator");
  if (h.attributes & ~static_cast<uint32_t>(kAttributesKnown))
    return invalid_argument("stream header: attribute bits " + std::to_string(h.attributes) +
                            " use reserved bits (format version 1 defines bits 0-2)");
  if (h.codec_config.size() > limits.max_codec_config)
    return invalid_argument("stream header: codec config of " + std::to_string(h.codec_config.size()) +
                            " bytes exceeds the limit " + std::to_string(limits.max_codec_config));
  return ok_status();
}

std::vector<uint8_t> encode_stream_header(const StreamHeader& h) {
  std::vector<uint8_t> out;
  ByteWriter w(out);
  w.u16(kVersionMajor);
  w.u16(kVersionMinor);
  w.u32(0);  // flags
  w.u32(h.timebase_num);
  w.u32(h.timebase_den);
  w.u32(h.codec_id);
  w.u16(h.codec_version);
  w.u16(0);  // reserved
  w.u32(h.attributes);
  w.u32(static_cast<uint32_t>(h.codec_config.size()));
  w.bytes(h.codec_config);
  return out;
}

Result<StreamHeader> decode_stream_header(const uint8_t* payload, size_t size, const ContainerLimits& limits,
                                          const std::string& what, uint16_t* file_minor) {
  ByteReader r(payload, size, what);
  const uint16_t major = r.u16();
  const uint16_t minor = r.u16();
  if (!r.ok()) return r.status();
  if (major != kVersionMajor)
    return unsupported(what + ": format version " + std::to_string(major) + "." + std::to_string(minor) +
                       " (this reader reads version " + std::to_string(kVersionMajor) + ".x)");
  StreamHeader h;
  const uint32_t flags = r.u32();
  h.timebase_num = r.u32();
  h.timebase_den = r.u32();
  h.codec_id = r.u32();
  h.codec_version = r.u16();
  const uint16_t reserved16 = r.u16();
  h.attributes = r.u32();
  const uint64_t config_size = r.count(r.u32(), limits.max_codec_config, 1, "codec config size");
  if (!r.ok()) return r.status();
  ULTRON_RETURN_IF_ERROR(check_reserved(what, "flags", flags, minor));
  ULTRON_RETURN_IF_ERROR(check_reserved(what, "reserved field", reserved16, minor));
  ULTRON_RETURN_IF_ERROR(
      check_reserved(what, "attributes", h.attributes & ~static_cast<uint32_t>(kAttributesKnown), minor));
  if (h.timebase_num == 0 || h.timebase_den == 0)
    return corrupt(what + ": time base " + std::to_string(h.timebase_num) + "/" + std::to_string(h.timebase_den) +
                   " has a zero term");
  const uint8_t* config = r.bytes(config_size);
  h.codec_config.assign(config, config + config_size);
  // Fields a later minor version appends come after the config.
  if (minor <= kVersionMinor) ULTRON_RETURN_IF_ERROR(r.finish());
  if (file_minor) *file_minor = minor;
  return h;
}

}  // namespace ult
}  // namespace ultron
