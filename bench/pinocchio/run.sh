#!/usr/bin/env bash
# Pinocchio vs robot-sim: verifies that both compute the same dynamics for the project's
# arms, times both the same way and prints a table. See README.md beside this file.
#
# Usage: bench/pinocchio/run.sh [options]
#   --big             also time our Panda, chain12, chain20 (builds examples/timing.rs
#                     with --cfg timing_big; needs a macro that handles 7-20 joints)
#   --skip-check      skip the verification step
#   --check-only      verify, do not time
#   --target-ms MS    length of one timing batch (default 20)
#   --batches N       batches per figure; the median is reported (default 31)
#   --check-timeout S seconds allowed per `robot-sim eval` call (default 60); an arm whose
#                     eval takes longer is reported NOT VERIFIED by eval (not a failure);
#                     the generated-code check still covers it when it is compiled in
#   --strict          an arm that could not be verified fails the run
#   --rebuild         rebuild pin_bench even if it is up to date
# Environment: PIN_SPEC (default "pin>=4,<5"), PYTHON (default python3), CXX (default g++).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
VENV="$HERE/.venv"
PY="${PYTHON:-python3}"
CXX="${CXX:-g++}"
PIN_SPEC="${PIN_SPEC:-pin>=4,<5}"

BIG=0 CHECK=1 TIME=1 TARGET_MS=20 BATCHES=31 CHECK_TIMEOUT=60 STRICT="" REBUILD=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --big) BIG=1 ;;
    --skip-check) CHECK=0 ;;
    --check-only) TIME=0 ;;
    --target-ms) TARGET_MS="$2"; shift ;;
    --batches) BATCHES="$2"; shift ;;
    --check-timeout) CHECK_TIMEOUT="$2"; shift ;;
    --strict) STRICT="--strict" ;;
    --rebuild) REBUILD=1 ;;
    -h|--help) sed -n '2,17p' "$0"; exit 0 ;;
    *) echo "run.sh: unknown option $1" >&2; exit 2 ;;
  esac
  shift
done

MODELS=(
  models/planar_2r.toml
  models/planar_3r.toml
  examples/models/puma560.toml
  examples/models/panda.toml
  examples/models/chain12.toml
  examples/models/chain20.toml
)

step() { printf '\n== %s\n' "$*"; }
mkdir -p "$BUILD/models" "$BUILD/results"
cd "$ROOT"

# 1. Python venv with Pinocchio (C++ headers and libraries under site-packages/cmeel.prefix).
step "venv: $PIN_SPEC cmeel-eigen cmeel-boost"
if [[ ! -x "$VENV/bin/python" ]]; then
  "$PY" -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --upgrade pip
fi
if ! "$VENV/bin/python" -c "import pinocchio" 2>/dev/null; then
  "$VENV/bin/pip" install --quiet "$PIN_SPEC" cmeel-eigen cmeel-boost
fi
VPY="$VENV/bin/python"
PREFIX="$("$VPY" -c 'import sysconfig, os; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')"
PIN_VERSION="$("$VPY" -c 'import pinocchio; print(pinocchio.__version__)')"
for d in "$PREFIX/include/pinocchio" "$PREFIX/include/eigen3" "$PREFIX/include/boost"; do
  [[ -d "$d" ]] || { echo "run.sh: $d missing: is the venv complete?" >&2; exit 1; }
done
echo "Pinocchio $PIN_VERSION, prefix $PREFIX"

# 2. pin_bench: header-only use of Pinocchio, so every template is compiled here with
#    -O3 -march=native (as Pinocchio's own benchmarks are). Slow (~2 min): only when stale.
BIN="$BUILD/pin_bench"
if [[ $REBUILD == 1 || ! -x "$BIN" || "$HERE/pin_bench.cpp" -nt "$BIN" ]]; then
  step "building pin_bench ($CXX, log in build/gxx.log)"
  "$CXX" -std=c++17 -O3 -march=native -DNDEBUG \
    -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
    -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
    -Wno-stringop-overread -Wno-array-bounds \
    -I"$PREFIX/include" -I"$PREFIX/include/eigen3" \
    "$HERE/pin_bench.cpp" -o "$BIN.tmp" \
    -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" >"$BUILD/gxx.log" 2>&1 \
    || { tail -40 "$BUILD/gxx.log" >&2; echo "run.sh: pin_bench failed to build" >&2; exit 1; }
  mv "$BIN.tmp" "$BIN"
fi

# 3. The model files as plain numbers for pin_bench.
step "converting model files"
for m in "${MODELS[@]}"; do
  name="$(basename "$m" .toml)"
  "$VPY" "$HERE/convert.py" "$m" "$BUILD/models/$name.txt"
  echo "$m -> build/models/$name.txt"
done

# Our side: the CLI (for eval) and the timing example.
build_timing() {
  if [[ $BIG == 1 ]]; then
    # The generated code of 7-20 joints overflows rustc's default stack (in LLVM's debug
    # info pass): give it more unless the caller chose a size.
    RUST_MIN_STACK="${RUST_MIN_STACK:-268435456}" \
      cargo rustc --release --quiet --example timing -- --cfg timing_big
  else
    cargo build --release --quiet --example timing
  fi
}

# 4. Verification: Pinocchio against robot-sim's closed form (robot-sim eval) and against
#    the generated code (timing --dump) at the same states.
if [[ $CHECK == 1 ]]; then
  step "building robot-sim (for eval) and examples/timing"
  cargo build --release --quiet --bin robot-sim
  build_timing
  "$ROOT/target/release/examples/timing" --dump 4 >"$BUILD/results/generated-dump.jsonl"
  step "verifying the conversion (tolerance 1e-9 relative)"
  "$VPY" "$HERE/check.py" --timeout "$CHECK_TIMEOUT" $STRICT \
    --generated "$BUILD/results/generated-dump.jsonl" \
    --json "$BUILD/results/check.json" "${MODELS[@]}"
fi

# 5. Timing: Pinocchio, then ours, then the table.
if [[ $TIME == 1 ]]; then
  [[ $CHECK == 1 ]] || { step "building examples/timing"; build_timing; }
  # Arm by arm, Pinocchio then ours, so that both see about the same machine load.
  step "timing Pinocchio $PIN_VERSION and robot-sim (${BATCHES} batches of ~${TARGET_MS} ms per figure)"
  : >"$BUILD/results/pinocchio.jsonl"
  : >"$BUILD/results/robot-sim.jsonl"
  for m in "${MODELS[@]}"; do
    name="$(basename "$m" .toml)"
    "$BIN" time "$BUILD/models/$name.txt" "$TARGET_MS" "$BATCHES" | tee -a "$BUILD/results/pinocchio.jsonl"
    "$ROOT/target/release/examples/timing" --target-ms "$TARGET_MS" --batches "$BATCHES" \
      --arms "$name" | tee -a "$BUILD/results/robot-sim.jsonl"
  done
  step "results (also in build/results/table.md; min over batches: build/results/table-min.md)"
  "$VPY" "$HERE/table.py" "$BUILD/results/pinocchio.jsonl" "$BUILD/results/robot-sim.jsonl" \
    --markdown "$BUILD/results/table.md"
  "$VPY" "$HERE/table.py" --stat min "$BUILD/results/pinocchio.jsonl" \
    "$BUILD/results/robot-sim.jsonl" --markdown "$BUILD/results/table-min.md" >/dev/null
fi
