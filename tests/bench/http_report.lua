-- wrk script pieces shared by the HTTP load benchmark (./run bench-http): every request carries
-- the bearer token from $MOTIONKB_TOKEN, the body and method come from $MOTIONKB_BODY and
-- $MOTIONKB_METHOD, and done() prints one line of JSON (requests/s, latency percentiles in
-- microseconds, errors).
local token = os.getenv("MOTIONKB_TOKEN") or ""
local body = os.getenv("MOTIONKB_BODY")
wrk.method = os.getenv("MOTIONKB_METHOD") or "GET"
wrk.headers["Authorization"] = "Bearer " .. token
if body ~= nil and body ~= "" then
  wrk.body = body
  wrk.headers["Content-Type"] = "application/json"
end

function done(summary, latency, requests)
  local seconds = summary.duration / 1e6
  local errors = summary.errors.connect + summary.errors.read + summary.errors.write +
                 summary.errors.timeout + summary.errors.status
  io.write(string.format(
    '{"requests": %d, "seconds": %.3f, "requests_per_second": %.1f, ' ..
    '"latency_us": {"p50": %d, "p90": %d, "p99": %d, "max": %d, "mean": %.1f}, ' ..
    '"errors": %d, "bytes": %d}\n',
    summary.requests, seconds, summary.requests / seconds,
    latency:percentile(50), latency:percentile(90), latency:percentile(99), latency.max,
    latency.mean, errors, summary.bytes))
end
