#!/usr/bin/env bash
# Hardening checks (issue 6): sanitizer builds, a short fuzz run, and the checks of the
# Prometheus/Grafana/Kubernetes files. Each phase builds only the targets it runs, so the
# whole script stays within about 25 minutes on 2 cores.
#
#   deploy/hardening.sh [rules] [asan] [tsan] [fuzz]     (no argument: all four, in this order)
#
#   rules  promtool check config / check rules / test rules; the dashboard's JSON and its
#          PromQL; YAML syntax of compose and the Kubernetes manifests; kustomize render
#   asan   AddressSanitizer + UndefinedBehaviorSanitizer build of core/, the torch-free DGN
#          code and server/ with their unit tests (and the server end-to-end test), then
#          ctest over them
#   tsan   ThreadSanitizer build of the server tests and of the shield's thread tests, then
#          ctest over the model-registry and hot-swap tests and the tests of the shield's
#          threads (names containing Swap, Registry, ForkJoin, Clusters, Overlap or
#          ShieldThreads),
#          with deploy/tsan.supp
#   fuzz   libFuzzer targets of tests/fuzz, each run for UAVCR_FUZZ_SECONDS over its corpus in
#          tests/fuzz/corpus/<target>/ (new inputs go to a scratch corpus in the build dir)
#
# With clang (the default), asan and fuzz share one build, <prefix>-asan, configured with
# ASan/UBSan plus libFuzzer's coverage instrumentation, so core/ and server/ are compiled
# once for both; without clang, asan builds with UAVCR_SANITIZER_CXX and fuzz is skipped
# with an error.
#
# Environment:
#   UAVCR_HARDENING_DIR  build directory prefix (default <repo>/build): <prefix>-asan, -tsan
#   UAVCR_JOBS           parallel build jobs (default: nproc)
#   UAVCR_SANITIZER_CXX  C++ compiler of the asan and tsan builds (default: clang++ when
#                        installed, else c++)
#   UAVCR_FUZZ_SECONDS   seconds per fuzz target (default 30)
#   UAVCR_FUZZ_SEED      libFuzzer -seed, fixed so that CI runs repeat (default 1)
#   UAVCR_TSAN_PATTERN   ctest -R pattern of the tsan phase (default
#                        Swap|Registry|ForkJoin|Clusters|Overlap|ShieldThreads|WorkPool)
#
# The sanitizer builds configure with UAVCR_WITH_TORCH=OFF: no phase needs a torch target,
# and Debian's LibTorch is not instrumented.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
prefix="${UAVCR_HARDENING_DIR:-$repo/build}"
jobs="${UAVCR_JOBS:-$(nproc)}"
fuzz_seconds="${UAVCR_FUZZ_SECONDS:-30}"
tsan_pattern="${UAVCR_TSAN_PATTERN:-Swap|Registry|ForkJoin|Clusters|Overlap|ShieldThreads|WorkPool}"
default_cxx=c++
command -v clang++ >/dev/null && default_cxx=clang++
sanitizer_cxx="${UAVCR_SANITIZER_CXX:-$default_cxx}"

phases=("$@")
((${#phases[@]})) || phases=(rules asan tsan fuzz)
passed=0
failed=0
failures=()

log() { printf '\n== hardening %s: %s\n' "$1" "$2"; }

# configure <dir> <cmake args...>: every run, so that an existing cache takes the options
# given here (cheap: CMake only regenerates what changed). The compiler is fixed at the
# first configure of a directory.
configure() {
  local dir="$1"
  shift
  cmake -S "$repo" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE=RelWithDebInfo -DUAVCR_WITH_TORCH=OFF \
    "$@" >"$dir.configure.log" 2>&1 ||
    { cat "$dir.configure.log"; return 1; }
}

# Phony ninja targets of <dir> matching the extended regex <pattern>.
targets_matching() {
  ninja -C "$1" -t targets all | sed -n 's/^\([A-Za-z0-9_.-]*\): phony$/\1/p' | grep -E "$2" || true
}

# Runs ctest in <dir> over the tests of the built binaries (gtest_discover_tests registers
# a <target>_NOT_BUILT placeholder for every test binary that was not built).
run_ctest() {
  local dir="$1"
  shift
  (cd "$dir" && ctest --output-on-failure --timeout 900 --parallel "$jobs" -E '_NOT_BUILT$' "$@")
}

phase_rules() {
  local d="$repo/deploy"
  promtool check config "$d/prometheus/prometheus.yml"
  promtool check rules "$d/prometheus/alerts.yml"
  promtool test rules "$d/prometheus/rule_tests.yml"
  # The dashboard: valid JSON, the provisioned data source, and every PromQL expression
  # parsed by promtool (as recording rules, with Grafana's variables replaced).
  local tmp
  tmp="$(mktemp -d)"
  python3 - "$d/grafana/dashboards/uavcr.json" "$d/grafana/provisioning/datasources/prometheus.yml" \
    "$tmp/dashboard_rules.yml" <<'EOF'
import json, re, sys
dash = json.load(open(sys.argv[1]))
uid = re.search(r"^\s*uid:\s*(\S+)", open(sys.argv[2]).read(), re.M).group(1)
exprs = []
def walk(node):
    if isinstance(node, dict):
        ds = node.get("datasource")
        if isinstance(ds, dict) and ds.get("type") == "prometheus" and ds.get("uid") != uid:
            sys.exit(f"dashboard: data source uid {ds.get('uid')!r} is not the provisioned {uid!r}")
        if isinstance(node.get("expr"), str):
            exprs.append(node["expr"])
        for v in node.values():
            walk(v)
    elif isinstance(node, list):
        for v in node:
            walk(v)
walk(dash)
if dash.get("schemaVersion", 0) < 36:
    sys.exit("dashboard: schemaVersion below 36")
subst = {"$__rate_interval": "1m", "$__interval": "1m", "$__range": "1h", "$job": ".*", "$instance": ".*"}
with open(sys.argv[3], "w") as out:
    out.write("groups:\n  - name: dashboard\n    rules:\n")
    for i, e in enumerate(exprs):
        for k, v in subst.items():
            e = e.replace(k, v)
        out.write(f"      - record: dashboard:expr{i}\n        expr: {json.dumps(e)}\n")
print(f"dashboard: {len(dash['panels'])} panels, {len(exprs)} queries")
EOF
  promtool check rules "$tmp/dashboard_rules.yml"
  rm -rf "$tmp"
  # YAML syntax of the compose file, the provisioning files and the manifests.
  if python3 -c 'import yaml' 2>/dev/null; then
    python3 - "$d/compose.yaml" "$d"/grafana/provisioning/*/*.yml "$d"/k8s/*.yaml <<'EOF'
import sys, yaml
for path in sys.argv[1:]:
    docs = [doc for doc in yaml.safe_load_all(open(path)) if doc is not None]
    if not docs:
        sys.exit(f"{path}: empty")
print(f"yaml: {len(sys.argv) - 1} files parse")
EOF
  else
    echo "yaml: python3-yaml not installed, YAML syntax not checked"
  fi
  if command -v kubectl >/dev/null; then
    kubectl kustomize "$d/k8s" >/dev/null && echo "kustomize: deploy/k8s renders"
  else
    echo "kustomize: kubectl not installed, not rendered"
  fi
  if command -v shellcheck >/dev/null; then
    shellcheck "$d/hardening.sh" "$d/soak.sh" && echo "shellcheck: clean"
  fi
}

# The ASan/UBSan build; with clang it also carries the fuzz targets.
configure_asan() {
  if [[ "$("$sanitizer_cxx" --version 2>/dev/null)" == *clang* ]]; then
    configure "$1" -DCMAKE_CXX_COMPILER="$sanitizer_cxx" -DUAVCR_SANITIZE=ON -DUAVCR_FUZZ=ON \
      -DCMAKE_CXX_FLAGS=-fsanitize=fuzzer-no-link
  else
    configure "$1" -DCMAKE_CXX_COMPILER="$sanitizer_cxx" -DUAVCR_SANITIZE=ON
  fi
}

phase_asan() {
  local dir="$prefix-asan"
  configure_asan "$dir"
  local targets
  mapfile -t targets < <(targets_matching "$dir" \
    '^(core_[a-z0-9_]+_test|cli_[a-z0-9_]+_test|io_[a-z0-9_]+_test|report_[a-z0-9_]+_test|model_[a-z0-9_]+_test|server(_[a-z0-9_]+)?_test)$')
  ((${#targets[@]})) || { echo "asan: no test targets found"; return 1; }
  echo "asan: building ${#targets[@]} test binaries: ${targets[*]}"
  ninja -C "$dir" -j "$jobs" "${targets[@]}"
  # The fuzzers' corpus replays (fuzz_*_corpus) belong to the fuzz phase.
  ASAN_OPTIONS="detect_leaks=1:strict_string_checks=1:detect_stack_use_after_return=1" \
    UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" run_ctest "$dir" -LE fuzz
}

phase_tsan() {
  local dir="$prefix-tsan"
  configure "$dir" -DCMAKE_CXX_COMPILER="$sanitizer_cxx" -DUAVCR_TSAN=ON
  # The in-process server test binaries, not the end-to-end ones (their ctest names start
  # with the binary's name, then the suite: server_test.HotSwapTest.*, ...).
  local targets
  mapfile -t targets < <(targets_matching "$dir" '^server(_[a-z0-9_]+)?_test$' | grep -v '_e2e_')
  ((${#targets[@]})) || { echo "tsan: no server test binary"; return 1; }
  # And the shield's threads: the fork-join pool, the clusters spread over it and the checks
  # that overlap the policy.
  targets+=(core_fork_join_test core_shield_test)
  echo "tsan: building ${targets[*]}"
  ninja -C "$dir" -j "$jobs" "${targets[@]}"
  # deploy/tsan.supp: Debian's gRPC, protobuf and abseil are not instrumented, so reports
  # through them are dropped; races between our own threads still fail the phase.
  TSAN_OPTIONS="halt_on_error=1:second_deadlock_stack=1:suppressions=$repo/deploy/tsan.supp" \
    run_ctest "$dir" -R "$tsan_pattern"
}

phase_fuzz() {
  local dir="$prefix-asan"
  [[ "$("$sanitizer_cxx" --version 2>/dev/null)" == *clang* ]] ||
    { echo "fuzz: needs clang (libFuzzer); UAVCR_SANITIZER_CXX=$sanitizer_cxx"; return 1; }
  configure_asan "$dir"
  ninja -C "$dir" -j "$jobs" uavcr-fuzzers
  local fuzzer name corpus work status=0
  for fuzzer in "$dir"/fuzz/*_fuzzer; do
    name="$(basename "$fuzzer" _fuzzer)"
    corpus="$repo/tests/fuzz/corpus/$name"
    work="$dir/fuzz-work/$name"
    mkdir -p "$work/corpus" "$work/artifacts"
    echo "fuzz: $name for ${fuzz_seconds}s over $corpus"
    # New inputs go to the scratch corpus (first directory), never into the repository.
    if ! UBSAN_OPTIONS="print_stacktrace=1:halt_on_error=1" "$fuzzer" \
      -seed="${UAVCR_FUZZ_SEED:-1}" -max_total_time="$fuzz_seconds" -timeout=25 -rss_limit_mb=2048 -print_final_stats=1 \
      -artifact_prefix="$work/artifacts/" "$work/corpus" "$corpus" >"$work/log" 2>&1; then
      tail -n 60 "$work/log"
      echo "fuzz: $name FAILED; reproducer in $work/artifacts/ (add it to $corpus once fixed)"
      status=1
    else
      grep -E '^stat::number_of_executed_units|^#[0-9]+[[:space:]]+DONE' "$work/log" | tr '\n' ' '
      echo
    fi
  done
  return "$status"
}

for phase in "${phases[@]}"; do
  case "$phase" in
    rules | asan | tsan | fuzz) ;;
    *) echo "hardening: unknown phase '$phase' (rules, asan, tsan, fuzz)" >&2; exit 2 ;;
  esac
  log "$phase" "start"
  start=$SECONDS
  # A subshell outside any condition, so that `set -e` stops the phase at its first error.
  set +e
  (
    set -e
    "phase_$phase"
  )
  rc=$?
  set -e
  if ((rc == 0)); then
    passed=$((passed + 1))
    log "$phase" "ok in $((SECONDS - start)) s"
  else
    failed=$((failed + 1))
    failures+=("$phase")
    log "$phase" "FAILED after $((SECONDS - start)) s"
  fi
done

((failed == 0)) || echo "hardening: failed phases: ${failures[*]}"
echo "hardening: $passed passed, $failed failed"
((failed == 0))
