#pragma once

#include <string>

#include "server/http_types.h"

namespace rl::server {

// GET / and GET /{file}, /vendor/{file}, /vendor/images/{file}: the operator web page from a
// folder (mapserver --web-root DIR, built by web/build.sh). Only plain names of
// [A-Za-z0-9._-] that do not start with '.', so no path can leave the folder. 404 for a
// missing file.
Response HandleStaticFile(const Request& request, const std::string& web_root);

}  // namespace rl::server
