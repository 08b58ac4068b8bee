#include "server/handlers/healthz.h"

#include "server/query_params.h"
#include "server/responses.h"

namespace rl::server {

Response HandleHealthz(const Request& request, const mapdb::MapReader& store) {
  const Format error_format = ErrorFormatFor(request);
  if (Status s = CheckQueryKeys(request, {"format"}); !s.ok()) {
    return ErrorResponse(s, error_format);
  }
  const StatusOr<Format> format = ParseFormat(request, /*allow_geojson=*/false);
  if (!format.ok()) return ErrorResponse(format.status(), error_format, "format");
  const StatusOr<Revision> revision = store.GetRevision();
  if (!revision.ok()) {
    // Whatever failed underneath, the service is not ready: 503, so balancers route around it.
    return ErrorResponse(revision.status().WithContext("map store"), *format, "", 503);
  }
  Response response;
  const std::string rev = std::to_string(revision->value());
  if (*format == Format::kJson) {
    response.content_type = kJsonContentType;
    response.body = "{\"status\":\"ok\",\"revision\":" + rev + "}\n";
  } else {
    response.body = "ok revision=" + rev + "\n";
  }
  response.SetHeader("Cache-Control", "no-store");
  return response;
}

}  // namespace rl::server
