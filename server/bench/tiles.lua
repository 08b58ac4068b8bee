-- wrk script: GET /api/v1/tiles/<id>, cycling over every tile id listed in the file named by
-- the TILE_IDS environment variable (one id per line). Each wrk thread starts at a different
-- offset so the threads do not request the same tile in lockstep.
local ids = {}
for line in io.lines(os.getenv("TILE_IDS")) do
  if line ~= "" then ids[#ids + 1] = line end
end
if #ids == 0 then error("no tile ids in " .. os.getenv("TILE_IDS")) end

local thread_index = 0
function setup(thread)
  thread:set("offset", thread_index * 7919)
  thread_index = thread_index + 1
end

local n = 0
function request()
  n = n + 1
  local id = ids[((offset or 0) + n) % #ids + 1]
  return wrk.format("GET", "/api/v1/tiles/" .. id)
end

function done(summary, latency, requests)
  io.write(string.format("non2xx_or_errors=%d\n", summary.errors.status + summary.errors.connect
                          + summary.errors.read + summary.errors.write + summary.errors.timeout))
end
