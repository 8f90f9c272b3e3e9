// The bytes of a .ult over HTTP for the streaming decoder, from segment N
// on, fetched the way the server allows: against ultron-server, its
// index.json and two range requests (the prefix, then segments N..); against
// any static server (nginx, a CDN), the footer and the index by range
// requests first (format-spec/ult.md §9); a live file through the server's
// splice (?from_segment=N), which goes on as the file grows; and when none of
// that is possible, the whole file (the decoder then skips what is before N),
// as for a URL that names a splice itself.
#pragma once

#include <cstdint>
#include <memory>
#include <optional>
#include <string>

#include "ultron/byte_source.h"
#include "ultron/status.h"

namespace ultron::cli {

struct HttpUltSelection {
  uint64_t first_segment = 0;
  std::optional<uint64_t> last_segment;  // nullopt: to the end
  double timeout_s = 30;                 // connect, and each wait for bytes
};

// Range requests leave gaps: each read's bytes are the file's from
// last_read_offset() on (a splice's, for the server's splice of a live file).
class HttpUltSource : public ByteSource {
 public:
  virtual uint64_t last_read_offset() const = 0;
  // A whole file or a splice ends with the footer; byte ranges do not.
  virtual bool ends_with_footer() const = 0;
};

// `how` is set to the way taken, for the user ("index.json, then range requests").
Result<std::unique_ptr<HttpUltSource>> open_http_ult(const std::string& url, const HttpUltSelection& selection,
                                                  std::string* how);

}  // namespace ultron::cli
