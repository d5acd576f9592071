#!/usr/bin/env bash
# Soak run: the real uavcr-server under `uavcr-sim load` for N minutes while the hot-swap
# drill activates model versions every few seconds. Reports the server's memory (VmRSS from
# /proc/<pid>/status) at start, after warm-up and at the end, sampled every 10 s, and the
# failed requests and swaps. Exits 1 when a request failed, a swap failed or the server did
# not shut down cleanly.
#
#   deploy/soak.sh [--minutes N] [--swap-every S] [--uavs N] [--concurrency C] [--warmup S]
#                  [--model-dir DIR]
#
#   --minutes      measured duration (default 10)
#   --warmup       seconds of load without swaps before the reference RSS sample (default 60)
#   --swap-every   seconds between activations (default 3)
#   --uavs         UAVs per snapshot (default 4)
#   --concurrency  requests in flight (default 8)
#   --model-dir    model root to serve (default deploy/models); copied to a scratch root
#                  where every version is also published again as a second version, so the
#                  drill swaps between two versions instead of reloading one
# Environment: UAVCR_BUILD_DIR (default <repo>/build) holds bin/uavcr-server and bin/uavcr-sim.
# Everything runs on 127.0.0.1 with ports the server picks.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UAVCR_BUILD_DIR:-$repo/build}"
minutes=10
swap_every=3
uavs=4
concurrency=8
warmup=60
model_dir="$repo/deploy/models"
while (($#)); do
  case "$1" in
    --minutes) minutes="$2"; shift 2 ;;
    --swap-every) swap_every="$2"; shift 2 ;;
    --uavs) uavs="$2"; shift 2 ;;
    --concurrency) concurrency="$2"; shift 2 ;;
    --warmup) warmup="$2"; shift 2 ;;
    --model-dir) model_dir="$2"; shift 2 ;;
    -h | --help) sed -n '2,20p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
    *) echo "soak: unknown argument $1 (see --help)" >&2; exit 2 ;;
  esac
done
server_bin="$build/bin/uavcr-server"
sim_bin="$build/bin/uavcr-sim"
for bin in "$server_bin" "$sim_bin"; do
  [[ -x "$bin" ]] || { echo "soak: $bin is not built (set UAVCR_BUILD_DIR)" >&2; exit 2; }
done
[[ -d "$model_dir" ]] || { echo "soak: model root $model_dir does not exist" >&2; exit 2; }

work="$(mktemp -d "${TMPDIR:-/tmp}/uavcr-soak-XXXXXX")"
server_pid=""
sampler_pid=""
# shellcheck disable=SC2317  # invoked by the trap
cleanup() {
  if [[ -n "$sampler_pid" ]]; then kill "$sampler_pid" 2>/dev/null || true; fi
  if [[ -n "$server_pid" ]]; then kill "$server_pid" 2>/dev/null || true; fi
}
trap cleanup EXIT

# Scratch model root: each version as given, plus a copy published as <highest + 1> (its
# model.json's "version" rewritten; the weights checksum does not cover model.json).
mkdir -p "$work/models"
cp -R "$model_dir"/. "$work/models/"
for name_dir in "$work"/models/*/; do
  [[ -d "$name_dir" ]] || continue
  highest="$(find "$name_dir" -mindepth 1 -maxdepth 1 -type d -regex '.*/[1-9][0-9]*' -printf '%f\n' |
    sort -n | tail -n1)"
  [[ -n "$highest" ]] || continue
  next=$((highest + 1))
  cp -R "$name_dir$highest" "$name_dir.soak-$next"
  sed -i -E "s/\"version\": *\"?$highest\"?/\"version\": \"$next\"/" "$name_dir.soak-$next/model.json"
  mv -T "$name_dir.soak-$next" "$name_dir$next"
  echo "soak: $(basename "$name_dir") versions $highest and $next"
done

rss_kb() { awk '/^VmRSS:/ {print $2}' "/proc/$1/status" 2>/dev/null || echo 0; }

# The server's /metrics over bash's /dev/tcp (no HTTP client needed).
metrics() {
  local host="${1%:*}" port="${1##*:}"
  exec 3<>"/dev/tcp/$host/$port"
  printf 'GET /metrics HTTP/1.0\r\nHost: %s\r\n\r\n' "$1" >&3
  cat <&3
  exec 3<&-
}

"$server_bin" --model-dir="$work/models" --listen=127.0.0.1:0 --admin-listen=127.0.0.1:0 \
  --metrics-listen=127.0.0.1:0 --poll-interval=1s --port-file="$work/ports" \
  --log-level=warn 2>"$work/server.log" &
server_pid=$!
for _ in $(seq 1 600); do
  [[ -s "$work/ports" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { cat "$work/server.log"; echo "soak: server died" >&2; exit 1; }
  sleep 0.1
done
[[ -s "$work/ports" ]] || { echo "soak: server wrote no port file" >&2; exit 1; }
listen="$(sed -n 's/^listen=//p' "$work/ports")"
admin="$(sed -n 's/^admin=//p' "$work/ports")"
metrics_addr="$(sed -n 's/^metrics=//p' "$work/ports")"
for _ in $(seq 1 600); do
  text="$(metrics "$metrics_addr" 2>/dev/null || true)"
  grep -q '^uavcr_serving 1' <<<"$text" && break
  sleep 0.1
done
rss_start="$(rss_kb "$server_pid")"
echo "soak: server pid $server_pid on $listen (admin $admin, metrics $metrics_addr), RSS ${rss_start} kB"

# Warm-up: the same load without swaps, so allocator pools and gRPC buffers reach their
# working size before the reference sample.
"$sim_bin" load --target "$listen" --method advisories --uavs "$uavs" \
  --concurrency "$concurrency" --duration "$warmup" --warmup 0 --quiet >"$work/warmup.txt" 2>&1
rss_warm="$(rss_kb "$server_pid")"
echo "soak: after ${warmup} s warm-up RSS ${rss_warm} kB"

(
  while kill -0 "$server_pid" 2>/dev/null; do
    echo "$SECONDS $(rss_kb "$server_pid")"
    sleep 10
  done
) >"$work/rss.txt" &
sampler_pid=$!

duration=$((minutes * 60))
echo "soak: ${minutes} min of advisories (${uavs} UAVs, concurrency ${concurrency}), swap every ${swap_every} s"
set +e
"$sim_bin" load --target "$listen" --method advisories --uavs "$uavs" \
  --concurrency "$concurrency" --duration "$duration" --warmup 0 \
  --swap-every "$swap_every" --admin "$admin" --json "$work/report.json" --quiet \
  >"$work/load.txt" 2>&1
load_rc=$?
set -e
rss_end="$(rss_kb "$server_pid")"
kill "$sampler_pid" 2>/dev/null || true
wait "$sampler_pid" 2>/dev/null || true
sampler_pid=""
rss_peak="$(awk 'BEGIN {m = 0} $2 > m {m = $2} END {print m}' "$work/rss.txt")"
metrics "$metrics_addr" >"$work/metrics.txt" 2>/dev/null || true

kill -TERM "$server_pid"
set +e
wait "$server_pid"
server_rc=$?
set -e
server_pid=""

cat "$work/load.txt"
json_field() {  # json_field <key>: the first "key": number of the report
  grep -oE "\"$1\": *-?[0-9.]+" "$work/report.json" | head -n1 | sed -E 's/.*: *//'
}
requests="$(json_field requests)"
ok="$(json_field ok)"
failed_requests="$(json_field failed_requests)"
swaps="$(json_field swaps)"
swap_failures="$(json_field swap_failures)"
p99="$(json_field p99)"
growth=$((rss_end - rss_warm))
echo
echo "soak: duration ${minutes} min, requests ${requests:-?}, ok ${ok:-?}, failed ${failed_requests:-?}, p99 ${p99:-?} ms"
echo "soak: swaps ${swaps:-?}, failed swaps ${swap_failures:-?}"
echo "soak: server RSS start ${rss_start} kB, after warm-up ${rss_warm} kB, end ${rss_end} kB" \
  "(growth after warm-up ${growth} kB, peak ${rss_peak} kB)"
echo "soak: RSS samples (s kB): $(tr '\n' ' ' <"$work/rss.txt")"
echo "soak: server exit code ${server_rc} after SIGTERM; load exit code ${load_rc}"

status=0
[[ "$load_rc" -eq 0 ]] || status=1
[[ "${failed_requests:-1}" == 0 ]] || status=1
[[ "${swap_failures:-1}" == 0 ]] || status=1
[[ "$server_rc" -eq 0 ]] || { status=1; tail -n 20 "$work/server.log"; }
if ((status == 0)); then
  echo "soak: PASS"
  rm -rf "$work"
else
  echo "soak: FAIL (scratch files and server log in $work)"
fi
exit "$status"
