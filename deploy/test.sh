#!/usr/bin/env bash
# Sets up (deploy/setup.sh) and runs the whole test suite: the hardening checks
# (deploy/hardening.sh: Prometheus/Grafana/Kubernetes files, ASan+UBSan and TSan builds with
# their tests, a short libFuzzer run), then every ctest test of the Release build.
#   UAVCR_HARDENING=0  skip the hardening checks (a quick local run)
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UAVCR_BUILD_DIR:-$repo/build}"
"$repo/deploy/setup.sh"
if [[ "${UAVCR_HARDENING:-1}" != 0 ]]; then
  UAVCR_HARDENING_DIR="${UAVCR_HARDENING_DIR:-$build}" "$repo/deploy/hardening.sh"
fi
cd "$build"
ctest --output-on-failure --parallel "${UAVCR_TEST_JOBS:-2}" --timeout 900
