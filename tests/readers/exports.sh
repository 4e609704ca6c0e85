# Writes the exported files that the reader checks open, through whatever the strand-studio
# command line can write (and readers_gltf_writer, the studio's own glTF writer), and lists them in
# DIR/manifest.tsv, one file a line:
#   NAME <tab> PRESET <tab> ROOTS
# NAME is relative to DIR; PRESET the preset the writer applied (studio = metres, y up); ROOTS the
# strand roots the file must hold, in studio world coordinates (metres, y up): a JSON list of
# [x, y, z], "sidecar" (in DIR/writer/gltf_writer.json) or "-" (not known; counts and bounds are
# then checked from the file itself).
# The studio writes the demo scene as 10000 fibres of 100 points; Blender gets it without them
# (write_exports DIR blender), a few hundred strands from `groom` instead.
# Sourced by gltf_validator.sh and blender_import.sh; needs SS_STUDIO and SS_GLTF_WRITER.

# Three strands, centimetres, z up, roots first: what a groom from another tool looks like.
readonly KNOWN_STRANDS_OBJ='# three strands, centimetres, z up
v 0 0 170
v 0 -1 160
v 0 -2 150
v 0 -2 140
v 5 -2 168
v 5 -3 158
v 6 -4 148
v -4 3 169
v -4 3 159
v -5 4 149
v -5 5 139
v -6 5 129
l 1 2 3 4
l 5 6 7
l 8 9 10 11 12
'
# The same roots in studio coordinates: (x, y, z) cm z up -> (x, z, -y) / 100.
readonly KNOWN_ROOTS='[[0, 1.7, 0], [0.05, 1.68, 0.02], [-0.04, 1.69, -0.03]]'

# Whether `strand-studio SUBCOMMAND --help` mentions WORD.
studio_help_has() {
  "$SS_STUDIO" "$1" --help 2>/dev/null | grep -q -- "$2"
}

# Runs a writer command; a failure is reported and counted, not fatal, so that every reader check
# still runs on the files the other commands wrote.
export_failures=0
run_writer() {
  local log
  if ! log="$("$@" 2>&1)"; then
    echo "FAILED to write: $*" >&2
    echo "$log" | tail -5 >&2
    export_failures=$((export_failures + 1))
    return 1
  fi
  return 0
}

add_file() {  # NAME PRESET ROOTS
  [ -f "$dir/$1" ] && printf '%s\t%s\t%s\n' "$1" "$2" "$3" >> "$dir/manifest.tsv"
  return 0
}

write_exports() {  # DIR [READER]: READER blender leaves out the demo's million hair points
  dir="$1"
  reader="${2:-}"
  rm -rf "$dir"
  mkdir -p "$dir"
  : > "$dir/manifest.tsv"
  printf '%s' "$KNOWN_STRANDS_OBJ" > "$dir/known_zup_cm.obj"

  # Strands through `convert` (metres, y up today; a preset's units and axes once it has --preset).
  local ext preset
  for ext in ply obj; do
    run_writer "$SS_STUDIO" convert "$dir/known_zup_cm.obj" "$dir/known.$ext" --scale 0.01 --up z &&
      add_file "known.$ext" studio "$KNOWN_ROOTS"
  done
  run_writer "$SS_STUDIO" groom --demo straight --count 200 --points 16 --out "$dir/groom.hair" || true
  if [ -f "$dir/groom.hair" ]; then
    for ext in ply obj; do
      run_writer "$SS_STUDIO" convert "$dir/groom.hair" "$dir/groom.$ext" && add_file "groom.$ext" studio -
    done
  fi
  if studio_help_has convert --preset; then
    for preset in blender unreal maya houdini; do
      for ext in ply obj; do
        run_writer "$SS_STUDIO" convert "$dir/known_zup_cm.obj" "$dir/known_$preset.$ext" \
          --scale 0.01 --up z --preset "$preset" && add_file "known_$preset.$ext" "$preset" "$KNOWN_ROOTS"
      done
    done
  fi

  # glTF through the command line, when it writes glTF.
  if studio_help_has convert gltf; then
    for ext in glb gltf; do
      run_writer "$SS_STUDIO" convert "$dir/known_zup_cm.obj" "$dir/known.$ext" --scale 0.01 --up z &&
        add_file "known.$ext" studio "$KNOWN_ROOTS"
    done
  fi
  if studio_help_has groom glb; then
    run_writer "$SS_STUDIO" groom --demo straight --count 200 --points 16 --out "$dir/groom.glb" &&
      add_file groom.glb studio -
  fi
  if "$SS_STUDIO" export --help >/dev/null 2>&1; then
    # Blender gets the demo without its million hair points (its importer takes minutes on them).
    local nodes=()
    [ "$reader" = blender ] && nodes=(--nodes Head,Guides,Cameras)
    for ext in glb gltf; do
      run_writer "$SS_STUDIO" export --demo wavy "${nodes[@]}" --out "$dir/export_wavy.$ext" &&
        add_file "export_wavy.$ext" studio -
    done
    if [ "$reader" != blender ]; then
      run_writer "$SS_STUDIO" export --demo wavy --nodes Hair --out "$dir/export_wavy_hair.glb" &&
        add_file export_wavy_hair.glb studio -
    fi
    for preset in blender unreal maya houdini; do
      run_writer "$SS_STUDIO" export --demo wavy "${nodes[@]}" --preset "$preset" \
        --out "$dir/export_wavy_$preset.glb" &&
        add_file "export_wavy_$preset.glb" studio -  # glTF stays metres / y up under every preset
    done
  fi

  # glTF through the studio's writer (File ▸ Export, Animate ▸ Export) without the command line.
  local small=()
  [ "$reader" = blender ] && small=(--small)
  if run_writer "$SS_GLTF_WRITER" "$dir/writer" "${small[@]}"; then
    local f
    [ "$reader" = blender ] || add_file writer/demo_straight.glb studio sidecar
    [ "$reader" = blender ] || add_file writer/demo_straight.gltf studio sidecar
    for f in demo_straight_guides.glb demo_straight_guides_blender.glb tetra_hair.glb \
             tetra_animated.glb; do
      add_file "writer/$f" studio sidecar
    done
  fi
}
