// ultron-server: serves the .ult files of a directory over HTTP/1.1.
#pragma once

#include "server_context.h"
#include "ultron/status.h"

namespace ultron::server {

// Builds the catalogue, listens, and runs until SIGTERM or SIGINT; then stops
// accepting, lets the responses in progress finish (live ones end at once,
// cleanly) for up to shutdown_timeout_s, and returns.
Status run_server(const ServerOptions& options);

}  // namespace ultron::server
