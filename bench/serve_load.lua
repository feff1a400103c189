-- wrk script for bench/run_serve_bench.sh: GETs the request paths listed in $PATHS (one per
-- line) in turn, each thread from its own offset, and stops a thread after $MAX_PER_THREAD
-- answers: a run sends at most that many requests per thread, for at most wrk's -d seconds.
local paths, count, max, offset = {}, 0, tonumber(os.getenv("MAX_PER_THREAD")), 0
for line in io.lines(os.getenv("PATHS")) do paths[#paths + 1] = line end

function init(args) offset = math.random(#paths) end

function request()
  count = count + 1
  return wrk.format("GET", paths[(offset + count) % #paths + 1])
end

function response(status, headers, body)
  if count >= max then wrk.thread:stop() end
end
