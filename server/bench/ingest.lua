-- wrk script: POST /api/v1/observations with a fresh batch id per request. The body is the
-- file named by BATCH_REST (an ObservationBatch without batch_id, from fleet_bench_fixture)
-- with field 1 (batch_id) prepended: Protobuf fields may come in any order.
local f = assert(io.open(os.getenv("BATCH_REST"), "rb"))
local rest = f:read("*a")
f:close()
local token = os.getenv("TOKEN")
local run = os.getenv("RUN_ID") or tostring(os.time())

local thread_index = 0
function setup(thread)
  thread:set("tid", thread_index)
  thread_index = thread_index + 1
end

local n = 0
function request()
  n = n + 1
  local id = string.format("bench-%s-%d-%d", run, tid or 0, n)
  local body = "\10" .. string.char(#id) .. id .. rest
  return wrk.format("POST", "/api/v1/observations",
    { ["Content-Type"] = "application/x-protobuf", ["Authorization"] = "Bearer " .. token }, body)
end

function done(summary, latency, requests)
  io.write(string.format("non2xx_or_errors=%d\n", summary.errors.status + summary.errors.connect
                          + summary.errors.read + summary.errors.write + summary.errors.timeout))
end
