#!/usr/bin/env bash
# Builds and runs the fuzz targets of tests/fuzz (docs/reliability.md).
#   bash tests/fuzz/run.sh --build                 configure and build them (clang, ASan, UBSan)
#   bash tests/fuzz/run.sh TARGET SECONDS [RUNS]   a long run on the growing corpus, for SECONDS
#                                                  or RUNS executions, whichever ends first
#   bash tests/fuzz/run.sh all SECONDS [RUNS]      every target in turn
#   bash tests/fuzz/run.sh --short TARGET RUNS     the test suite's run: a fresh copy of the
#                                                  seeds, -seed=1 -runs=RUNS (the same inputs
#                                                  every time); exit 77 (skipped) when not built
# The build lives in $SS_FUZZ_BUILD (default build/fuzz). Findings are written to
# $SS_FUZZ_BUILD/artifacts/TARGET/; the corpus grows in $SS_FUZZ_BUILD/corpus/TARGET/.
set -euo pipefail

source_dir="$(cd "$(dirname "${BASH_SOURCE[0]}")/../.." && pwd)"
fuzz_build="${SS_FUZZ_BUILD:-$source_dir/build/fuzz}"
targets_file="$source_dir/tests/fuzz/targets.txt"
# A reader may allocate at most this much for one input; more is reported as a finding.
malloc_limit_mb=512

target_names() { grep -E '^[a-z]' "$targets_file" | awk '{print $1}'; }

build() {
  if ! command -v clang++ >/dev/null 2>&1; then
    echo "fuzz: clang++ is missing (Debian packages clang, libfuzzer-14-dev)" >&2
    return 1
  fi
  CC=clang CXX=clang++ cmake -S "$source_dir" -B "$fuzz_build" -DSS_FUZZ=ON \
    -DCMAKE_BUILD_TYPE=Fuzz -DCMAKE_CXX_FLAGS_FUZZ=-O1 -DCMAKE_C_FLAGS_FUZZ=-O1 \
    -DSS_BUILD_TESTS=OFF -DSS_BUILD_BENCH=OFF >/dev/null
  cmake --build "$fuzz_build" -j "$(nproc)" --target ss_fuzz
  rm -rf "$fuzz_build/seeds"  # the writers may have changed
  write_seeds
}

# The seed corpora, written into a folder of their own and renamed into place, so that runs
# started together (ctest -j) never see a half-written set; the first rename wins.
write_seeds() {
  local tmp
  tmp="$(mktemp -d "$fuzz_build/seeds.XXXXXX")"
  "$fuzz_build/tests/fuzz/fuzz_seeds" "$tmp"
  mv -T "$tmp" "$fuzz_build/seeds" 2>/dev/null || rm -rf "$tmp"
}

# Seeds of TARGET into DIR: the project's writers (fuzz_seeds), then the third-party samples of
# ../shared/thirdparty (up to 256 KiB each) that are in the target's format.
seed_corpus() {
  local target="$1" dir="$2" seeds="$fuzz_build/seeds"
  [ -d "$seeds" ] || write_seeds
  mkdir -p "$dir"
  [ -d "$seeds/$target" ] && cp -n "$seeds/$target"/* "$dir"/
  local samples="$source_dir/../shared/thirdparty" pattern=""
  case "$target" in
    hair) pattern='*.hair' ;;
    usc_data) pattern='*.data' ;;
    ct2hair_bin) pattern='*.bin' ;;
    strand_ply) pattern='*.ply' ;;
    obj_polylines) pattern='*.obj' ;;
  esac
  if [ -n "$pattern" ] && [ -d "$samples" ]; then
    find "$samples" -type f -name "$pattern" -size -257k -exec cp -n {} "$dir"/ \;
  fi
  return 0
}

fuzzer_options() {  # TARGET
  local dict="$source_dir/tests/fuzz/dict/$1.dict"
  echo "-malloc_limit_mb=$malloc_limit_mb -rss_limit_mb=2048 -timeout=20 -max_len=8192"
  [ -f "$dict" ] && echo "-dict=$dict"
  return 0
}

# libFuzzer's log without its line per new or reduced input.
quiet_log() { grep -v '^#[0-9]*[[:space:]]*\(NEW\|REDUCE\|pulse\)' "$1" | head -n 200 || true; }

binary_of() { echo "$fuzz_build/tests/fuzz/fuzz_$1"; }

check_target() {
  if ! target_names | grep -qx "$1"; then
    echo "fuzz: no target '$1' (tests/fuzz/targets.txt lists: $(target_names | tr '\n' ' '))" >&2
    exit 2
  fi
}

short_run() {  # TARGET RUNS
  local target="$1" runs="$2" bin
  check_target "$target"
  bin="$(binary_of "$target")"
  if [ ! -x "$bin" ]; then
    echo "fuzz: $bin is not built; skipping (bash tests/fuzz/run.sh --build builds it; needs" \
         "clang and libfuzzer-14-dev)"
    exit 77
  fi
  local work
  work="$(mktemp -d)"
  trap 'rm -rf "$work"' EXIT
  seed_corpus "$target" "$work/corpus"
  mkdir -p "$work/artifacts"
  local status=0
  # shellcheck disable=SC2046
  "$bin" $(fuzzer_options "$target") -seed=1 -runs="$runs" -print_final_stats=1 \
    -artifact_prefix="$work/artifacts/" "$work/corpus" >"$work/log" 2>&1 || status=$?
  quiet_log "$work/log"
  if [ -n "$(ls -A "$work/artifacts")" ]; then
    mkdir -p "$fuzz_build/artifacts/$target"
    cp "$work/artifacts"/* "$fuzz_build/artifacts/$target"/
    echo "fuzz: $target found inputs that fail, kept in $fuzz_build/artifacts/$target/" >&2
    exit 1
  fi
  exit "$status"
}

long_run() {  # TARGET SECONDS [RUNS]
  local target="$1" seconds="$2" runs="${3:--1}" bin
  check_target "$target"
  bin="$(binary_of "$target")"
  [ -x "$bin" ] || build
  seed_corpus "$target" "$fuzz_build/corpus/$target"
  mkdir -p "$fuzz_build/artifacts/$target"
  local status=0 log="$fuzz_build/artifacts/$target/last-run.log"
  # shellcheck disable=SC2046
  "$bin" $(fuzzer_options "$target") -max_total_time="$seconds" -runs="$runs" -print_final_stats=1 \
    -artifact_prefix="$fuzz_build/artifacts/$target/" "$fuzz_build/corpus/$target" >"$log" 2>&1 ||
    status=$?
  quiet_log "$log"
  return "$status"
}

case "${1:-}" in
  --build) build ;;
  --short) [ $# -eq 3 ] || { echo "usage: run.sh --short TARGET RUNS" >&2; exit 2; }
           short_run "$2" "$3" ;;
  all) [ $# -ge 2 ] || { echo "usage: run.sh all SECONDS [RUNS]" >&2; exit 2; }
       failed=0
       for t in $(target_names); do long_run "$t" "$2" "${3:--1}" || failed=1; done
       exit "$failed" ;;
  ""|-h|--help) sed -n '2,12p' "${BASH_SOURCE[0]}" | sed 's/^# \{0,1\}//'; exit 0 ;;
  *) [ $# -ge 2 ] || { echo "usage: run.sh TARGET SECONDS [RUNS]" >&2; exit 2; }
     long_run "$1" "$2" "${3:--1}" ;;
esac
