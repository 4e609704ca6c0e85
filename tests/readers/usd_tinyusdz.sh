#!/bin/sh
# ctest usd_tinyusdz_reader: writes sample layers with test_usd_export and reads them with
# TinyUSDZ (npm package tinyusdz) under node. Exits 77 (ctest: skipped) without node or the
# package. The package is looked for in $SS_TINYUSDZ_DIR, then in the build's tools folder
# ($SS_TOOLS_DIR, where `run.sh test` installs it), then in npm's global folder.
# usage: usd_tinyusdz.sh TEST_USD_EXPORT_BINARY OUTPUT_DIR
binary=$1
out=$2
if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: node is not installed (Debian: apt-get install nodejs npm)"
  exit 77
fi
dir=${SS_TINYUSDZ_DIR:-}
if [ -z "$dir" ] && [ -f "${SS_TOOLS_DIR:-/nonexistent}/node_modules/tinyusdz/tinyusdz.js" ]; then
  dir="$SS_TOOLS_DIR/node_modules/tinyusdz"
fi
if [ -z "$dir" ] && command -v npm >/dev/null 2>&1; then
  dir="$(npm root -g 2>/dev/null)/tinyusdz"
fi
if [ -z "$dir" ] || [ ! -f "$dir/tinyusdz.js" ] || [ ! -f "$dir/tinyusdz.wasm" ]; then
  echo "SKIP: the npm package tinyusdz is not installed" \
    "(\`bash packaging/run.sh test\` installs it into build/tools; or set SS_TINYUSDZ_DIR)"
  exit 77
fi
rm -rf "$out" && mkdir -p "$out" || exit 1
SS_USD_READER_DIR="$out" "$binary" --gtest_filter='UsdReaderSamples.*' || exit 1
for f in scene.usda scene_blender.usda animated.usda; do
  [ -f "$out/$f" ] || { echo "FAIL: $f was not written"; exit 1; }
done
exec node "$(dirname "$0")/usd_tinyusdz_check.mjs" "$dir" "$out"
