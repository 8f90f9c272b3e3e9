// From a request to a response plan: which resource, which status, which
// headers, which body. No I/O beyond the file's metadata (fstat, the
// container's index); the bytes are streamed by the connection.
#pragma once

#include <cstdint>
#include <memory>
#include <string>

#include "body_source.h"
#include "catalogue.h"
#include "http_request.h"
#include "response.h"

namespace ultron::server {

struct ResponsePlan {
  ResponseHead head;
  std::shared_ptr<ServedFile> file;  // whose byte ranges the body holds
  std::unique_ptr<BodySource> body;  // null: no body (HEAD, 304)
  bool live = false;                 // the body waits for the file to grow
};

// 405 for other methods (with Allow), 400 for a body or a bad target, 404 for
// a name that is not acceptable or not in the catalogue; then the file
// (200/206/304/416), a splice (?from_segment, ?segments) or index.json.
ResponsePlan route_request(const HttpRequest& req, const Catalogue& catalogue, const LiveContext& live);

// A plain-text error; `keep_alive` false closes the connection after it.
ResponsePlan error_response(int status, const std::string& why, bool keep_alive);

}  // namespace ultron::server
