#!/usr/bin/env bash
# ctest blender_import: writes strands and scenes through every writer that exists (tests/readers/
# exports.sh: OBJ and PLY from `convert`, glTF / GLB from the studio's writer and the command
# line) and imports each into Blender, headless, with one Blender run (blender_check.py): counts of
# curves and points, bounding boxes in metres and known roots where Blender puts them.
# Exit 77 (ctest: skipped) without blender, or without numpy for its glTF add-on.
set -euo pipefail
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
: "${SS_STUDIO:?}" "${SS_GLTF_WRITER:?}" "${SS_TEST_OUTPUT_DIR:?}"
blender="${SS_BLENDER:-blender}"

if ! command -v "$blender" >/dev/null 2>&1; then
  echo "SKIP: blender is not installed; \`bash packaging/run.sh test\` installs it" \
       "(packaging/test-packages.txt)"
  exit 77
fi
# Blender's glTF add-on needs numpy (Debian: python3-numpy, not a dependency of blender).
probe="$("$blender" -b --factory-startup --python-expr \
  'import numpy, bpy; print("SS_PROBE", bpy.app.version_string)' 2>&1 || true)"
if ! grep -q '^SS_PROBE' <<<"$probe"; then
  echo "SKIP: $blender cannot import numpy (install python3-numpy):"
  grep -i error <<<"$probe" | head -3
  exit 77
fi

source "$here/exports.sh"
out="$SS_TEST_OUTPUT_DIR/readers/blender_import"
write_exports "$out" blender

start=$EPOCHREALTIME
status=0
"$blender" -b --factory-startup --python "$here/blender_check.py" -- "$out" \
  --report "$out/blender_report.json" > "$out/blender.log" 2>&1 || status=$?
# Blender's own chatter (importer progress lines) is kept in the log; the checks' lines are shown.
grep -vE '^(Progress:|Blender quit|Read blend:|$)|^\s*\(\s*[0-9.]+ sec' "$out/blender.log" || true
awk -v a="$start" -v b="$EPOCHREALTIME" -v f="$out/blender.log" \
  'BEGIN { printf "blender run: %.1f s (log: %s)\n", b - a, f }'
if [ "$status" -eq 0 ] && ! grep -q 'files checked in' "$out/blender.log"; then
  echo "blender exited without finishing the checks"
  status=1
fi
if [ "$export_failures" -gt 0 ]; then
  echo "$export_failures writer commands failed (above)"
  [ "$status" -eq 0 ] && status=1
fi
exit "$status"
