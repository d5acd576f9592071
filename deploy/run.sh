#!/usr/bin/env bash
# The main job: set up (deploy/setup.sh), start uavcr-server on the bundled default model on
# loopback, and exercise it with the simulated-traffic client: closed-loop flights (3 and 4 UAVs
# through the service with and without the verifying shield, a scenario file through the
# service and in process, and a dense city as served), a load test against the health-check
# ceiling, the shield's cost, a hot-swap drill and the admin status.
# Prints what happened; results land in $UAVCR_OUT (default <repo>/out).
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UAVCR_BUILD_DIR:-$repo/build}"
out="${UAVCR_OUT:-$repo/out}"
episodes="${UAVCR_EPISODES:-200}"
load_s="${UAVCR_LOAD_SECONDS:-10}"

"$repo/deploy/setup.sh"
bin="$build/bin"
mkdir -p "$out"
rm -rf "$out/svg" "$out/ports"

# A private copy of the model root, so the swap drill's reloads never touch the repository.
models="$out/models"
rm -rf "$models"
cp -r "$repo/deploy/models" "$models"

"$bin/uavcr-server" --model-dir "$models" --listen 127.0.0.1:0 --admin-listen 127.0.0.1:0 \
  --metrics-listen 127.0.0.1:0 --port-file "$out/ports" 2>"$out/server.log" &
server_pid=$!
cleanup() { kill "$server_pid" 2>/dev/null || true; }
trap cleanup EXIT

for _ in $(seq 1 300); do
  [[ -s "$out/ports" ]] && break
  kill -0 "$server_pid" 2>/dev/null || { echo "run: the server exited:" >&2; cat "$out/server.log" >&2; exit 1; }
  sleep 0.1
done
[[ -s "$out/ports" ]] || { echo "run: the server did not bind its ports" >&2; exit 1; }
listen="$(sed -n 's/^listen=//p' "$out/ports")"
admin="$(sed -n 's/^admin=//p' "$out/ports")"
metrics="$(sed -n 's/^metrics=//p' "$out/ports")"
"$bin/uavcr-sim" health --target "$listen" --wait 30 >/dev/null
echo
echo "== uavcr-server on $listen (admin $admin, metrics http://$metrics/metrics), model root $models"
grep -E 'event=(model_activated|serving|plaintext)' "$out/server.log" | head -5 || true

section() { echo; echo "== $*"; }

section "closed-loop flights through the service: $episodes episodes each (held-out seeds)"
for k in 3 4; do
  "$bin/uavcr-sim" fly --target "$listen" --agents "$k" --episodes "$episodes" --seed 2026 \
    --json "$out/fly_${k}.json" --svg "$out/svg/agents_${k}"
  "$bin/uavcr-sim" fly --target "$listen" --agents "$k" --episodes "$episodes" --seed 2026 \
    --policy +shield --quiet --json "$out/fly_${k}_shield.json"
  "$bin/uavcr-sim" fly --target "$listen" --agents "$k" --episodes "$episodes" --seed 2026 \
    --policy mvp --json "$out/fly_${k}_mvp.json"
done

section "one scenario file, two front doors: through the service and in process (uavcr-train eval)"
"$bin/uavcr-sim" scenarios --agents 5 --count 100 --seed 11 \
  --out "$out/scenarios_5.json"
"$bin/uavcr-sim" fly --target "$listen" --scenarios "$out/scenarios_5.json" --episodes 100 \
  --quiet --json "$out/fly_file.json"
latest="$(find "$models/dgn" -mindepth 1 -maxdepth 1 -type d -regex '.*/[0-9]+' -printf '%f\n' |
  sort -n | tail -1)"
if [[ -x "$bin/uavcr-train" && -n "$latest" ]]; then
  "$bin/uavcr-train" eval --model "$models/dgn/$latest" \
    --scenarios "$out/scenarios_5.json" --json "$out/eval_file.json"
else
  echo "(no in-process comparison: uavcr-train is not built (UAVCR_WITH_TORCH=OFF) or no dgn version)"
fi

section "a dense city through the service as served (shielded; 500 UAVs, 2 minutes), against the same traffic unmitigated"
"$bin/uavcr-sim" fly --target "$listen" --city --uavs 500 --duration 120 --seed 7 \
  --policy +shield --json "$out/city.json"

section "load test: GetAdvisories with 4-UAV snapshots against the health-check ceiling (${load_s} s each)"
"$bin/uavcr-sim" load --target "$listen" --method advisories --uavs 4 --concurrency 8 \
  --duration "$load_s" --warmup 2 --compare-health --json "$out/load.json"

section "the verifying shield's cost: GetAdvisories with 4-UAV snapshots, shield off and on (${load_s} s each)"
"$bin/uavcr-sim" load --target "$listen" --method advisories --uavs 4 --concurrency 8 \
  --duration "$load_s" --warmup 2 --compare-shield --json "$out/load_shield.json"

section "hot-swap drill: activate the model versions in turn every 2 s under load"
"$bin/uavcr-sim" load --target "$listen" --method advisories --uavs 4 --concurrency 8 \
  --duration "$load_s" --swap-every 2 --admin "$admin" --json "$out/swap.json"

section "model admin: the server after the drill (uavcr-sim admin status)"
"$bin/uavcr-sim" admin status --admin "$admin"

section "metrics (excerpt)"
exec 3<>"/dev/tcp/${metrics%:*}/${metrics##*:}"
printf 'GET /metrics HTTP/1.0\r\nHost: localhost\r\n\r\n' >&3
grep -E '^uavcr_(requests_total|model_info|model_swaps_total|model_refused_loads_total|fallback_decisions_total)' <&3 | awk '$NF != 0' || true
exec 3>&-

kill -TERM "$server_pid"
wait "$server_pid" && status=0 || status=$?
trap - EXIT
section "server stopped (exit $status); results, pictures and the server log are in $out"
ls "$out"
