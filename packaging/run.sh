#!/usr/bin/env bash
# Sets up a Debian 12 machine for Strand Studio, builds it, and then either opens the studio on
# the demo scene (`demo`) or runs the whole test suite (`test`).
#   bash packaging/run.sh demo [studio options...]
#   bash packaging/run.sh test [ctest options...]
set -euo pipefail

here="$(cd "$(dirname "${BASH_SOURCE[0]}")/.." && pwd)"
cd "$here"
mode="${1:-demo}"
[ $# -gt 0 ] && shift
build_dir="${SS_BUILD_DIR:-build}"

install_missing_packages() {
  local missing=()
  while read -r pkg; do
    [ -z "$pkg" ] && continue
    case "$pkg" in \#*) continue ;; esac
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done < packaging/debian-packages.txt
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "strand-studio setup: installing ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "strand-studio setup: these Debian packages are missing and I am not root: ${missing[*]}" >&2
      exit 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -q
  "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
}

build() {
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${SS_CMAKE_ARGS:-}
  cmake --build "$build_dir" -j "$(nproc)"
}

install_missing_packages
build
case "$mode" in
  demo)
    exec "$build_dir/strand-studio" --demo wavy "$@"
    ;;
  test)
    exec ctest --test-dir "$build_dir" --output-on-failure --timeout 900 "$@"
    ;;
  *)
    echo "usage: bash packaging/run.sh demo|test" >&2
    exit 2
    ;;
esac
