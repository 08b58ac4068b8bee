#include "server/handlers/static_files.h"

#include <fstream>
#include <sstream>

#include "server/responses.h"

namespace rl::server {
namespace {

bool IsPlainName(const std::string& name) {
  if (name.empty() || name.size() > 128 || name[0] == '.') return false;
  for (char c : name) {
    const bool ok = (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || (c >= '0' && c <= '9') ||
                    c == '.' || c == '_' || c == '-';
    if (!ok) return false;
  }
  return true;
}

const char* ContentTypeOf(const std::string& name) {
  const size_t dot = name.rfind('.');
  const std::string ext = dot == std::string::npos ? "" : name.substr(dot + 1);
  if (ext == "html") return "text/html; charset=utf-8";
  if (ext == "js") return "text/javascript; charset=utf-8";
  if (ext == "css") return "text/css; charset=utf-8";
  if (ext == "png") return "image/png";
  if (ext == "svg") return "image/svg+xml";
  if (ext == "json") return "application/json";
  if (ext == "map") return "application/json";
  return "application/octet-stream";
}

}  // namespace

Response HandleStaticFile(const Request& request, const std::string& web_root) {
  std::string relative;
  if (request.path == "/") {
    relative = "index.html";
  } else {
    const std::string* file = request.PathParam("file");
    if (file == nullptr || !IsPlainName(*file)) {
      return ErrorResponse(NotFoundError("no such file"), Format::kJson, "path");
    }
    relative = *file;
    if (request.path.rfind("/vendor/images/", 0) == 0) {
      relative = "vendor/images/" + relative;
    } else if (request.path.rfind("/vendor/", 0) == 0) {
      relative = "vendor/" + relative;
    }
  }
  std::ifstream in(web_root + "/" + relative, std::ios::binary);
  if (!in) {
    return ErrorResponse(NotFoundError("no file '" + relative + "' in the web root" +
                                       (relative == "index.html"
                                            ? " (build it: web/build.sh, then --web-root)"
                                            : "")),
                         Format::kJson, "path");
  }
  std::stringstream body;
  body << in.rdbuf();
  Response r;
  r.content_type = ContentTypeOf(relative);
  r.body = body.str();
  r.SetHeader("Cache-Control", "no-cache");
  return r;
}

}  // namespace rl::server
