#pragma once

#include "mapdb/map_store.h"
#include "server/http_types.h"

namespace rl::server {

// GET /healthz[?format=json]
// Liveness and readiness in one: reads the map revision. 200 "ok revision=N" (text/plain, for
// load balancers and people; {"status":"ok","revision":N} with format=json), 503 with an Error
// body when the database does not answer. The wire API has no message for it: a health probe
// must be readable without the .proto files.
Response HandleHealthz(const Request& request, const mapdb::MapReader& store);

}  // namespace rl::server
