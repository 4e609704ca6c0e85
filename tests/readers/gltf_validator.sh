#!/usr/bin/env bash
# ctest gltf_validator: writes glTF and GLB through every writer that exists (tests/readers/
# exports.sh) and runs the Khronos glTF validator on each, and on the glTF files the C++ suite left
# in SS_TEST_OUTPUT_DIR (suite_gltf_files.txt). Fails on any validator error; prints warnings.
# Exit 77 (ctest: skipped) without node or the gltf-validator module.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
: "${SS_STUDIO:?}" "${SS_GLTF_WRITER:?}" "${SS_TEST_OUTPUT_DIR:?}"

if ! command -v node >/dev/null 2>&1; then
  echo "SKIP: node is not installed; \`bash packaging/run.sh test\` installs nodejs and gltf-validator"
  exit 77
fi
# Where run.sh installs the validator (SS_TOOLS_DIR, the build's tools folder), then ~/.cache.
export NODE_PATH="${SS_TOOLS_DIR:-/nonexistent}/node_modules:${HOME:-/nonexistent}/.cache/strand-studio/tools/node_modules${NODE_PATH:+:$NODE_PATH}"
if ! node -e "require('gltf-validator')" >/dev/null 2>&1; then
  echo "SKIP: the gltf-validator npm module is not installed (looked in $NODE_PATH);" \
       "\`bash packaging/run.sh test\` installs it when the npm registry is reachable"
  exit 77
fi

source "$here/exports.sh"
out="$SS_TEST_OUTPUT_DIR/readers/gltf_validator"
write_exports "$out"

files=()
while IFS=$'\t' read -r name _ _; do
  case "$name" in *.glb | *.gltf) files+=("$out/$name") ;; esac
done < "$out/manifest.tsv"
absent=()
while read -r rel writer; do
  case "$rel" in '' | \#*) continue ;; esac
  if [ -f "$SS_TEST_OUTPUT_DIR/$rel" ]; then
    files+=("$SS_TEST_OUTPUT_DIR/$rel")
  else
    absent+=("$rel ($writer)")
  fi
done < "$here/suite_gltf_files.txt"
if [ ${#absent[@]} -gt 0 ]; then
  echo "not validated, not written yet (run the whole suite, or those tests, first):"
  printf '  %s\n' "${absent[@]}"
fi

status=0
node "$here/validate_gltf.js" "${files[@]}" || status=$?
if [ "$export_failures" -gt 0 ]; then
  echo "$export_failures writer commands failed (above)"
  [ "$status" -eq 0 ] && status=1
fi
exit "$status"
