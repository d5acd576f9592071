#!/usr/bin/env bash
# Sets up (deploy/setup.sh) and runs the whole test suite with ctest.
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UAVCR_BUILD_DIR:-$repo/build}"
"$repo/deploy/setup.sh"
cd "$build"
ctest --output-on-failure --parallel "${UAVCR_TEST_JOBS:-2}" --timeout 900
