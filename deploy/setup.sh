#!/usr/bin/env bash
# Installs the Debian packages uavcr needs (only the missing ones), then configures and builds.
# Idempotent: with everything installed and built it only runs an incremental build.
#   UAVCR_BUILD_DIR  build directory (default: <repo>/build)
#   UAVCR_JOBS       parallel build jobs (default: nproc)
#   UAVCR_CMAKE_ARGS extra arguments for the configure step
set -euo pipefail
repo="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
build="${UAVCR_BUILD_DIR:-$repo/build}"
jobs="${UAVCR_JOBS:-$(nproc)}"

mapfile -t wanted < <(grep -v '^\s*#' "$repo/deploy/packages.txt" | sed '/^\s*$/d')
missing=()
for pkg in "${wanted[@]}"; do
  status="$(dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null || true)"
  [[ "$status" == "install ok installed" ]] || missing+=("$pkg")
done
if ((${#missing[@]})); then
  echo "setup: installing ${#missing[@]} missing package(s): ${missing[*]}"
  if [[ $(id -u) -ne 0 ]]; then
    echo "setup: installing packages needs root (run as root or install them yourself)" >&2
    exit 1
  fi
  export DEBIAN_FRONTEND=noninteractive
  apt-get update -q
  apt-get install -y -q --no-install-recommends "${missing[@]}"
else
  echo "setup: all ${#wanted[@]} packages present"
fi

generator=()
command -v ninja >/dev/null && generator=(-G Ninja)
if [[ ! -f "$build/CMakeCache.txt" ]]; then
  # shellcheck disable=SC2086
  cmake -S "$repo" -B "$build" "${generator[@]}" -DCMAKE_BUILD_TYPE=Release ${UAVCR_CMAKE_ARGS:-}
fi
cmake --build "$build" --parallel "$jobs"
echo "setup: built into $build"
