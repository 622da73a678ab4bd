#!/usr/bin/env bash
# The soak (./run soak [MINUTES]): `motionkb serve` over LIBRARY under mixed load for MINUTES,
# all on 127.0.0.1:
#   readers  wrk (tests/bench/soak_mix.lua: searches, clip lists, metadata, frames, groups,
#            skeletons, stats) with a reader token, in back-to-back 10 s runs;
#   writer   one loop with an admin token: upload a clip (POST /v1/clips, with tags), the same
#            name again (must be 409) and a stale If-Match (must be 412), a new revision of
#            it (PUT with If-Match), a group description (PUT /v1/groups), a tag
#            change through `motionkb tag` on the live library (the service has no tag
#            route: this is a second process taking the write lock), and deleting the clip
#            uploaded ten rounds before, so the library stays the same size.
# Every 10 s one JSON line: requests in the interval (readers and writer), errors (5xx,
# connection errors, unexpected answers: any non-2xx from the readers, any answer but the
# expected one from the writer) and the server's VmRSS/VmHWM from /proc/PID/status. Exits 1 on
# any 5xx or when the server dies, else 0; the last line sums up.
#
# usage: tests/bench/soak.sh MOTIONKB_BINARY LIBRARY WORK_DIR MINUTES
# (environment: MOTIONKB_SOAK_CONNECTIONS, wrk connections, default 6: today's server has one
# worker thread per connection, 8 by default, and the writer needs one.)
set -euo pipefail
bin=$1 lib=$2 dir=$3 minutes=$4
here=$(cd "$(dirname "$0")" && pwd)
connections=${MOTIONKB_SOAK_CONNECTIONS:-6}
mkdir -p "$dir"
rm -f "$dir"/writer.log "$dir"/stop "$dir"/serve.out "$dir"/serve.err

log() { printf '\033[1m==> %s\033[0m\n' "$*" >&2; }

reader=$("$bin" token add --library "$lib" --role reader --name soak-reader 2>/dev/null)
admin=$("$bin" token add --library "$lib" --role admin --name soak-writer 2>/dev/null)

"$bin" serve --library "$lib" --bind 127.0.0.1 --port 0 --access-log off \
  >"$dir/serve.out" 2>"$dir/serve.err" &
server=$!
url=""
for _ in $(seq 1 100); do
  url=$(sed -n 's/^listening on //p' "$dir/serve.out")
  [ -n "$url" ] && curl -sf "$url/v1/health" >/dev/null && break
  sleep 0.1
done
case "$url" in
  http://127.0.0.1:*) ;;
  *) echo "the server did not start: $(cat "$dir/serve.err")" >&2; kill "$server" 2>/dev/null; exit 1 ;;
esac

# The readers' clips: up to 20 spread over the library (all stored before the load), as
# ID:FRAMES (a frames range must lie inside the clip). Members come in name order, so each
# clip gives its frame_count, then its id.
pairs=$(curl -sf -H "Authorization: Bearer $reader" "$url/v1/clips?limit=1000" |
  grep -o -E '"(frame_count|id)": *[0-9]+' | grep -o -E '[0-9]+$' |
  awk 'NR % 2 == 1 {frames = $1; next} {print $1 ":" frames}')
ids=$(echo "$pairs" | cut -d: -f1)
count=$(echo "$pairs" | wc -l)
step=$(( count > 20 ? count / 20 : 1 ))
clips=$(echo "$pairs" | awk -v s="$step" 'NR % s == 1 || s == 1' | head -20 | paste -sd, -)
# The writer's bodies: two stored clips exported as BVH (an upload and its revision).
first=$(echo "$ids" | head -1)
second=$(echo "$ids" | sed -n 2p)
"$bin" export "#$first" --library "$lib" --format bvh -o "$dir/upload.bvh" >/dev/null
"$bin" export "#${second:-$first}" --library "$lib" --format bvh -o "$dir/revise.bvh" >/dev/null
log "soak: $url, $count clips, $minutes min, server pid $server"
echo "# readers, every 10 s: MOTIONKB_TOKEN=<reader token> MOTIONKB_SOAK_CLIPS=$clips" \
  "wrk -t2 -c$connections -d10s --timeout 5s -s tests/bench/soak_mix.lua $url"

# One line per writer request: "KIND CODE" (CODE 000 when the connection failed).
writer() {
  local n=0 code etag
  while [ ! -e "$dir/stop" ]; do
    n=$((n + 1))
    code=$(curl -s -o /dev/null -D "$dir/headers" -w '%{http_code}' -X POST \
      -H "Authorization: Bearer $admin" -H 'Content-Type: application/x-bvh' \
      --data-binary @"$dir/upload.bvh" "$url/v1/clips?name=soak-$n&group=soak/writer&tag=round=$n&tag=soak" || true)
    echo "upload $code" >>"$dir/writer.log"
    etag=$(sed -n 's/^[Ee][Tt][Aa][Gg]: *\(.*\)\r$/\1/p' "$dir/headers")
    # Two answers that must be 4xx: the name again (409), a stale If-Match (412).
    code=$(curl -s -o /dev/null -w '%{http_code}' -X POST \
      -H "Authorization: Bearer $admin" -H 'Content-Type: application/x-bvh' \
      --data-binary @"$dir/revise.bvh" "$url/v1/clips?name=soak-$n&group=soak/writer" || true)
    echo "conflict $code" >>"$dir/writer.log"
    code=$(curl -s -o /dev/null -w '%{http_code}' -X PUT -H "Authorization: Bearer $admin" \
      -H 'If-Match: "stale"' -H 'Content-Type: application/x-bvh' \
      --data-binary @"$dir/revise.bvh" "$url/v1/clips/soak-$n" || true)
    echo "stale 412:$code" >>"$dir/writer.log"
    code=$(curl -s -o /dev/null -w '%{http_code}' -X PUT -H "Authorization: Bearer $admin" \
      -H "If-Match: $etag" -H 'Content-Type: application/x-bvh' \
      --data-binary @"$dir/revise.bvh" "$url/v1/clips/soak-$n" || true)
    echo "revise $code" >>"$dir/writer.log"
    code=$(curl -s -o /dev/null -w '%{http_code}' -X PUT -H "Authorization: Bearer $admin" \
      -H 'Content-Type: application/json' -d "{\"description\": \"round $n\"}" \
      "$url/v1/groups/soak/writer" || true)
    echo "group $code" >>"$dir/writer.log"
    if "$bin" tag "soak-$n" "checked=$n" --library "$lib" >/dev/null 2>>"$dir/tag.err"; then
      echo "tag 0" >>"$dir/writer.log"
    else
      echo "tag 1" >>"$dir/writer.log"
    fi
    if [ $n -gt 10 ]; then
      code=$(curl -s -o /dev/null -w '%{http_code}' -X DELETE -H "Authorization: Bearer $admin" \
        "$url/v1/clips/soak-$((n - 10))" || true)
      echo "delete $code" >>"$dir/writer.log"
    fi
  done
}
writer &
writer_pid=$!

field() { sed -n "s/.*\"$1\": \([0-9]*\).*/\1/p" <<<"$2"; }
rss() { sed -n "s/^$1:[[:space:]]*\([0-9]*\) kB/\1/p" "/proc/$server/status" 2>/dev/null || true; }

intervals=$((minutes * 6))
[ "$intervals" -lt 1 ] && intervals=1
total_requests=0 total_5xx=0 total_connection=0 total_unexpected=0 seen=0 died=0
rss_curve=""
for i in $(seq 1 "$intervals"); do
  out=$(MOTIONKB_TOKEN=$reader MOTIONKB_SOAK_CLIPS=$clips \
    wrk -t2 -c"$connections" -d10s --timeout 5s -s "$here/soak_mix.lua" "$url" 2>&1 | tail -1) || true
  # The writer's answers in this interval.
  lines=$(wc -l <"$dir/writer.log")
  new=$(sed -n "$((seen + 1)),${lines}p" "$dir/writer.log")
  seen=$lines
  w_requests=$(grep -c . <<<"$new" || true)
  w_5xx=$(grep -c -E '[ :]5[0-9][0-9]$' <<<"$new" || true)
  w_connection=$(grep -c -E '[ :]000$' <<<"$new" || true)
  w_unexpected=$(grep -v -E '^(upload 201|conflict 409|stale 412:412|revise 200|group 200|tag 0|delete 204)$' <<<"$new" |
    grep -v -E '[ :](5[0-9][0-9]|000)$' | grep -c . || true)
  r_requests=$(field requests "$out")
  if [ -n "$r_requests" ]; then
    r_5xx=$(field 5xx "$out")
    r_other=$(( $(field 4xx "$out") + $(field other "$out") ))
    r_connection=$(( $(field connect "$out") + $(field read "$out") + $(field write "$out") +
      $(field timeout "$out") ))
  else
    log "wrk failed: $out"
    r_requests=0 r_5xx=0 r_other=0 r_connection=1
  fi
  alive=true
  kill -0 "$server" 2>/dev/null || { alive=false; died=1; }
  rss_kib=$(rss VmRSS) hwm_kib=$(rss VmHWM)
  requests=$((r_requests + w_requests))
  e5xx=$((r_5xx + w_5xx)) econn=$((r_connection + w_connection)) eunexp=$((r_other + w_unexpected))
  total_requests=$((total_requests + requests))
  total_5xx=$((total_5xx + e5xx)) total_connection=$((total_connection + econn))
  total_unexpected=$((total_unexpected + eunexp))
  rss_curve="$rss_curve${rss_curve:+,}${rss_kib:-0}"
  printf '{"t": %d, "requests": %d, "reader_requests": %d, "writer_requests": %d, "errors": {"5xx": %d, "connection": %d, "unexpected": %d}, "rss_kib": %s, "hwm_kib": %s, "server_alive": %s, "reader_latency_us": {"p50": %s, "p99": %s}}\n' \
    $((i * 10)) "$requests" "$r_requests" "$w_requests" "$e5xx" "$econn" "$eunexp" \
    "${rss_kib:-null}" "${hwm_kib:-null}" "$alive" "$(field p50 "$out" || true)" "$(field p99 "$out" || true)" |
    sed 's/: ,/: null,/g; s/: }/: null}/g'
  [ "$alive" = false ] && break
done

touch "$dir/stop"
wait "$writer_pid" || true
stopped=1
if kill -0 "$server" 2>/dev/null; then
  kill -INT "$server"
  wait "$server" && stopped=0 || stopped=$?
fi
printf '{"summary": true, "seconds": %d, "requests": %d, "errors": {"5xx": %d, "connection": %d, "unexpected": %d}, "server_died": %s, "clean_stop_exit": %d, "rss_kib_curve": [%s]}\n' \
  $((intervals * 10)) "$total_requests" "$total_5xx" "$total_connection" "$total_unexpected" \
  "$([ $died -eq 1 ] && echo true || echo false)" "$stopped" "$rss_curve"
if [ -s "$dir/tag.err" ]; then log "motionkb tag said: $(sort "$dir/tag.err" | uniq -c | head -5)"; fi
"$bin" check --library "$lib" >/dev/null || { log "check failed after the soak"; exit 1; }
[ "$total_5xx" -eq 0 ] && [ "$died" -eq 0 ]
