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

# Installs what the list file ($1) names and is missing. A line is a package, optionally followed
# by a command that also counts as the package being present.
install_missing_packages() {
  local missing=() pkg cmd
  while read -r pkg cmd; do
    [ -z "$pkg" ] && continue
    case "$pkg" in \#*) continue ;; esac
    [ -n "$cmd" ] && command -v "$cmd" >/dev/null 2>&1 && continue
    if ! dpkg-query -W -f='${Status}' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
      missing+=("$pkg")
    fi
  done < "$1"
  [ ${#missing[@]} -eq 0 ] && return 0
  echo "strand-studio setup: installing ${missing[*]}"
  local sudo=()
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then
      sudo=(sudo)
    else
      echo "strand-studio setup: these Debian packages are missing and I am not root: ${missing[*]}" >&2
      return 1
    fi
  fi
  export DEBIAN_FRONTEND=noninteractive
  "${sudo[@]}" apt-get update -q &&
    "${sudo[@]}" apt-get install -y -q --no-install-recommends "${missing[@]}"
}

# Test-only tools for the reader checks (tests/readers, docs/readers.md): Blender, numpy and node
# from Debian, the Khronos glTF validator from npm into the build's tools folder. Nothing here
# fails the set-up: without a tool its test is skipped and says why.
# Pinned versions of the npm readers: the Khronos glTF validator and TinyUSDZ (an independent USD
# parser, wasm).
npm_readers=(gltf-validator@2.0.0-dev.3.10 tinyusdz@0.9.0-rc10)
npm_reader_installed() {  # NAME@VERSION
  local name="${1%@*}" version="${1##*@}"
  grep -q "\"version\": \"$version\"" "$build_dir/tools/node_modules/$name/package.json" 2>/dev/null
}
install_test_tools() {
  install_missing_packages packaging/test-packages.txt ||
    echo "strand-studio setup: could not install packaging/test-packages.txt; the reader tests will skip" >&2
  local tools="$build_dir/tools" missing=() r
  for r in "${npm_readers[@]}"; do npm_reader_installed "$r" || missing+=("$r"); done
  [ ${#missing[@]} -eq 0 ] && return 0
  if ! command -v npm >/dev/null 2>&1; then
    echo "strand-studio setup: no npm; gltf_validator and usd_tinyusdz_reader will skip" >&2
    return 0
  fi
  mkdir -p "$tools"
  # All of them in one install: npm prunes packages it was not asked for.
  if ! npm install --prefix "$tools" --no-audit --no-fund --no-save --loglevel=error \
         --fetch-retries=1 --fetch-timeout=60000 \
         "${npm_readers[@]}" >/dev/null 2>"$tools/npm-install.log"; then
    echo "strand-studio setup: npm could not install ${missing[*]}" \
         "($tools/npm-install.log); their reader tests will skip" >&2
  fi
  return 0
}

build() {
  cmake -S . -B "$build_dir" -DCMAKE_BUILD_TYPE=Release ${SS_CMAKE_ARGS:-}
  cmake --build "$build_dir" -j "$(nproc)"
}

# The fuzz targets (tests/fuzz) are a second, clang-built tree inside the build folder; the suite's
# short fuzz run uses them. Without clang (packaging/test-packages.txt) those tests are skipped.
build_fuzz_targets() {
  if ! command -v clang++ >/dev/null 2>&1; then
    echo "strand-studio setup: no clang++; the fuzz_short tests will skip" >&2
    return 0
  fi
  SS_FUZZ_BUILD="$(cd "$build_dir" && pwd)/fuzz" bash tests/fuzz/run.sh --build
}

install_missing_packages packaging/debian-packages.txt || exit 1
[ "$mode" = test ] && install_test_tools
build
[ "$mode" = test ] && build_fuzz_targets
case "$mode" in
  demo)
    exec "$build_dir/strand-studio" --demo wavy "$@"
    ;;
  test)
    # The tests are independent (each writes under its own output folder): one per core.
    exec ctest --test-dir "$build_dir" --output-on-failure --timeout 900 -j "$(nproc)" "$@"
    ;;
  *)
    echo "usage: bash packaging/run.sh demo|test" >&2
    exit 2
    ;;
esac
