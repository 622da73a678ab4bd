-- The readers of the soak (./run soak): a weighted mix of searches, clip lists, clip metadata
-- and frames (f32 and JSON ranges), groups, skeletons and stats, every request with the bearer
-- token from $MOTIONKB_TOKEN, the clips from $MOTIONKB_SOAK_CLIPS (comma-separated ID:FRAMES,
-- all stored before the load starts and never deleted, so every answer should be a 2xx).
-- done() prints one line of JSON: requests, answers by class (2xx, 4xx, 5xx, other), socket
-- errors by kind and latency percentiles in microseconds.
local threads = {}

function setup(thread)
  thread:set("thread_id", #threads + 1)
  table.insert(threads, thread)
end

local requests = nil
answers_2xx, answers_4xx, answers_5xx, answers_other = 0, 0, 0, 0

local function build()
  local token = os.getenv("MOTIONKB_TOKEN") or ""
  local clips = {}
  for id, frames in string.gmatch(os.getenv("MOTIONKB_SOAK_CLIPS") or "1:1", "(%d+):(%d+)") do
    clips[#clips + 1] = {id = id, frames = tonumber(frames)}
  end
  local list = {}
  -- A fresh headers table per request: wrk.format writes Host and Content-Length into it.
  local function add(weight, method, path, body)
    local headers = {["Authorization"] = "Bearer " .. token}
    if body ~= nil then headers["Content-Type"] = "application/json" end
    local request = wrk.format(method, path, headers, body)
    for _ = 1, weight do list[#list + 1] = request end
  end
  add(6, "POST", "/v1/search", '{"types": ["walk"], "speed": {"target": 1.3}, "limit": 10}')
  add(2, "POST", "/v1/search", '{"gaits": ["walk", "run"], "level": "segments", "limit": 20}')
  add(2, "POST", "/v1/search", '{"text": "walk", "speed": {"min": 0.5, "max": 2}, "limit": 5}')
  add(4, "GET", "/v1/clips?limit=50")
  add(1, "GET", "/v1/clips?group=samples&limit=20")
  add(1, "GET", "/v1/groups")
  add(1, "GET", "/v1/skeletons")
  add(1, "GET", "/v1/stats")
  add(1, "GET", "/v1/health")
  for _, clip in ipairs(clips) do
    local frames = "/v1/clips/" .. clip.id .. "/frames"
    add(1, "GET", "/v1/clips/" .. clip.id)
    add(2, "GET", frames .. "?format=f32&from=0&to=" .. math.min(120, clip.frames))
    add(1, "GET", frames .. "?format=json&from=0&to=" .. math.min(10, clip.frames))
  end
  return list
end

function init(args)
  math.randomseed(os.time() + (thread_id or 0) * 7919)
end

function request()
  if requests == nil then requests = build() end
  return requests[math.random(#requests)]
end

function response(status, headers, body)
  if status >= 200 and status < 300 then
    answers_2xx = answers_2xx + 1
  elseif status >= 400 and status < 500 then
    answers_4xx = answers_4xx + 1
  elseif status >= 500 then
    answers_5xx = answers_5xx + 1
  else
    answers_other = answers_other + 1
  end
end

function done(summary, latency, requests)
  local c2, c4, c5, other = 0, 0, 0, 0
  for _, thread in ipairs(threads) do
    c2 = c2 + thread:get("answers_2xx")
    c4 = c4 + thread:get("answers_4xx")
    c5 = c5 + thread:get("answers_5xx")
    other = other + thread:get("answers_other")
  end
  local e = summary.errors
  io.write(string.format(
    '{"requests": %d, "seconds": %.3f, "2xx": %d, "4xx": %d, "5xx": %d, "other": %d, ' ..
    '"socket_errors": {"connect": %d, "read": %d, "write": %d, "timeout": %d}, ' ..
    '"latency_us": {"p50": %d, "p99": %d, "max": %d}}\n',
    summary.requests, summary.duration / 1e6, c2, c4, c5, other,
    e.connect, e.read, e.write, e.timeout,
    latency:percentile(50), latency:percentile(99), latency.max))
end
