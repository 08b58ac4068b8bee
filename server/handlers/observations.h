#pragma once

#include <cstdint>

#include "mapdb/observation_store.h"
#include "server/auth.h"
#include "server/http_types.h"

namespace rl::server {

struct ObservationIngestOptions {
  int64_t max_body_bytes = 8 << 20;  // Larger bodies get 413.
  mapdb::ObservationLimits limits;   // Records per batch (413 beyond), vertices, id lengths.
};

// POST /api/v1/observations: an rl.proto.v1.ObservationBatch (Content-Type
// application/x-protobuf) from a vehicle token. Checks, in order: token (401/403), rate per
// token (429 with Retry-After), body size (413), Content-Type (415), Protobuf parse (400),
// content (400 naming the record; 413 for too many records), then stores the batch in one
// committed transaction and answers 201 with an ObservationBatchAck, or 200 with duplicate=true
// for a batch id stored before. Every 4xx changes nothing. `?format=json` answers JSON.
Response HandlePostObservations(const Request& request, mapdb::ObservationStore& store,
                                const TokenStore& tokens, RateLimiter* rate_limiter,
                                const ObservationIngestOptions& options);

}  // namespace rl::server
