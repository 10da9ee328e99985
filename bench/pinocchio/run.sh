#!/usr/bin/env bash
# Pinocchio vs robot-sim: verifies that both compute the same dynamics for the project's
# arms, times both the same way and prints a table. See README.md beside this file.
#
# Usage: bench/pinocchio/run.sh [options]
#   --big             also time our Panda, chain12, chain20 (builds examples/timing.rs
#                     with --cfg timing_big; needs a macro that handles 7-20 joints)
#   --codegen         also Pinocchio's own code generation (CppADCodeGen): builds
#                     pin_cg_bench, which per arm generates and compiles aba/rnea/crba,
#                     checks them against plain Pinocchio and times them (adds ~4 min to
#                     the first run for building pin_cg_bench, then ~1-2 min per run)
#   --time-our-build  touch examples/timing.rs before building it, so that the build time
#                     recorded for the table is the example's whole compile (the macro's
#                     expansion and rustc/LLVM for every arm); otherwise it is whatever
#                     this run had to rebuild
#   --skip-check      skip the verification step
#   --check-only      verify, do not time
#   --target-ms MS    length of one timing batch (default 20)
#   --batches N       batches per figure; the median is reported (default 31)
#   --check-timeout S seconds allowed per `robot-sim eval` call (default 60); an arm whose
#                     eval takes longer is reported NOT VERIFIED by eval (not a failure);
#                     the generated-code check still covers it when it is compiled in
#   --strict          an arm that could not be verified fails the run
#   --rebuild         rebuild pin_bench (and pin_cg_bench) even if up to date
# Environment: PIN_SPEC (default "pin>=4,<5"), PYTHON (default python3), CXX (default g++),
# PIN_CG_CC (the C compiler for the generated code, full path; default /usr/bin/gcc),
# CARGO_TARGET_DIR (honoured: our binaries are looked up there).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
BUILD="$HERE/build"
VENV="$HERE/.venv"
PY="${PYTHON:-python3}"
CXX="${CXX:-g++}"
PIN_SPEC="${PIN_SPEC:-pin>=4,<5}"
TARGET="${CARGO_TARGET_DIR:-$ROOT/target}"

BIG=0 CODEGEN=0 TIME_OUR_BUILD=0 CHECK=1 TIME=1 TARGET_MS=20 BATCHES=31 CHECK_TIMEOUT=60
STRICT="" REBUILD=0
while [[ $# -gt 0 ]]; do
  case "$1" in
    --big) BIG=1 ;;
    --codegen) CODEGEN=1 ;;
    --time-our-build) TIME_OUR_BUILD=1 ;;
    --skip-check) CHECK=0 ;;
    --check-only) TIME=0 ;;
    --target-ms) TARGET_MS="$2"; shift ;;
    --batches) BATCHES="$2"; shift ;;
    --check-timeout) CHECK_TIMEOUT="$2"; shift ;;
    --strict) STRICT="--strict" ;;
    --rebuild) REBUILD=1 ;;
    -h|--help) sed -n '2,27p' "$0"; exit 0 ;;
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

# 1. Python venv with Pinocchio (C++ headers and libraries under site-packages/cmeel.prefix),
#    and CppAD + CppADCodeGen (headers) for Pinocchio's code generation.
PIP_PACKAGES=("$PIN_SPEC" cmeel-eigen cmeel-boost cmeel-cppad cmeel-cppadcodegen)
step "venv: ${PIP_PACKAGES[*]}"
if [[ ! -x "$VENV/bin/python" ]]; then
  "$PY" -m venv "$VENV"
  "$VENV/bin/pip" install --quiet --upgrade pip
fi
VPY="$VENV/bin/python"
PREFIX="$("$VPY" -c 'import sysconfig, os; print(os.path.join(sysconfig.get_paths()["purelib"], "cmeel.prefix"))')"
if ! "$VPY" -c "import pinocchio" 2>/dev/null || [[ ! -f "$PREFIX/include/cppad/cg.hpp" ]]; then
  "$VENV/bin/pip" install --quiet "${PIP_PACKAGES[@]}"
fi
PIN_VERSION="$("$VPY" -c 'import pinocchio; print(pinocchio.__version__)')"
for d in "$PREFIX/include/pinocchio" "$PREFIX/include/eigen3" "$PREFIX/include/boost" \
         "$PREFIX/include/cppad/cg"; do
  [[ -d "$d" ]] || { echo "run.sh: $d missing: is the venv complete?" >&2; exit 1; }
done
echo "Pinocchio $PIN_VERSION, prefix $PREFIX"

# 2. pin_bench: header-only use of Pinocchio, so every template is compiled here with
#    -O3 -march=native (as Pinocchio's own benchmarks are). Slow (~2 min): only when stale.
#    pin_cg_bench (--codegen) the same way (~4 min): Pinocchio's algorithms instantiated on
#    CppAD's AD<CG<double>>; the C code it generates at run time is compiled by gcc there.
build_cxx() { # NAME [extra link flags...]: build/NAME from NAME.cpp (+ pin_arm.hpp) if stale
  local name="$1" bin="$BUILD/$1"
  shift
  if [[ $REBUILD == 1 || ! -x "$bin" || "$HERE/$name.cpp" -nt "$bin" || "$HERE/pin_arm.hpp" -nt "$bin" ]]; then
    step "building $name ($CXX, log in build/$name.gxx.log)"
    "$CXX" -std=c++17 -O3 -march=native -DNDEBUG \
      -DBOOST_MPL_LIMIT_LIST_SIZE=30 -DBOOST_MPL_LIMIT_VECTOR_SIZE=30 \
      -DBOOST_MPL_CFG_NO_PREPROCESSED_HEADERS -DBOOST_FUSION_INVOKE_MAX_ARITY=12 \
      -Wno-stringop-overread -Wno-array-bounds \
      -I"$PREFIX/include" -I"$PREFIX/include/eigen3" \
      "$HERE/$name.cpp" -o "$bin.tmp" \
      -L"$PREFIX/lib" -Wl,-rpath,"$PREFIX/lib" "$@" >"$BUILD/$name.gxx.log" 2>&1 \
      || { tail -40 "$BUILD/$name.gxx.log" >&2; echo "run.sh: $name failed to build" >&2; exit 1; }
    mv "$bin.tmp" "$bin"
  fi
}
BIN="$BUILD/pin_bench"
CG_BIN="$BUILD/pin_cg_bench"
build_cxx pin_bench
[[ $CODEGEN == 1 ]] && build_cxx pin_cg_bench -ldl

# 3. The model files as plain numbers for pin_bench.
step "converting model files"
for m in "${MODELS[@]}"; do
  name="$(basename "$m" .toml)"
  "$VPY" "$HERE/convert.py" "$m" "$BUILD/models/$name.txt"
  echo "$m -> build/models/$name.txt"
done

# Our side: the CLI (for eval) and the timing example. The build's wall time goes into
# build/results/ours-build.json for the table (with --time-our-build, the whole example).
TIMING_BIN="$TARGET/release/examples/timing"
build_timing() {
  [[ $TIME_OUR_BUILD == 1 ]] && touch "$ROOT/examples/timing.rs"
  local before after t0 t1
  before="$(stat -c %Y "$TIMING_BIN" 2>/dev/null || echo 0)"
  t0="$(date +%s.%N)"
  if [[ $BIG == 1 ]]; then
    # The generated code of 7-20 joints overflows rustc's default stack (in LLVM's debug
    # info pass): give it more unless the caller chose a size.
    RUST_MIN_STACK="${RUST_MIN_STACK:-268435456}" \
      cargo rustc --release --quiet --example timing -- --cfg timing_big
  else
    cargo build --release --quiet --example timing
  fi
  t1="$(date +%s.%N)"
  after="$(stat -c %Y "$TIMING_BIN" 2>/dev/null || echo 0)"
  printf '{"seconds":%.1f,"rebuilt":%s,"touched":%s,"big":%s}\n' "$(awk -v a="$t0" -v b="$t1" 'BEGIN { print b - a }')" \
    "$([[ $before != "$after" ]] && echo true || echo false)" \
    "$([[ $TIME_OUR_BUILD == 1 ]] && echo true || echo false)" \
    "$([[ $BIG == 1 ]] && echo true || echo false)" >"$BUILD/results/ours-build.json"
}

# 4. Verification: Pinocchio against robot-sim's closed form (robot-sim eval) and against
#    the generated code (timing --dump) at the same states.
if [[ $CHECK == 1 ]]; then
  step "building robot-sim (for eval) and examples/timing"
  cargo build --release --quiet --bin robot-sim
  build_timing
  "$TIMING_BIN" --dump 4 >"$BUILD/results/generated-dump.jsonl"
  step "verifying the conversion (tolerance 1e-9 relative)"
  "$VPY" "$HERE/check.py" --timeout "$CHECK_TIMEOUT" $STRICT \
    --robot-sim "$TARGET/release/robot-sim" --pin-bench "$BIN" \
    --generated "$BUILD/results/generated-dump.jsonl" \
    --json "$BUILD/results/check.json" "${MODELS[@]}"
fi

# Pinocchio's code generation for one arm: generate, compile, check against plain Pinocchio
# (fails the run on a mismatch > 1e-9 relative) and, unless --check-only, time.
CG_JSONL="$BUILD/results/pinocchio-cg.jsonl"
run_cg() { # NAME [--check-only]
  local name="$1"
  shift
  "$CG_BIN" "$BUILD/models/$name.txt" "$BUILD/cg/$name" --target-ms "$TARGET_MS" \
    --batches "$BATCHES" "$@" | tee -a "$CG_JSONL"
}
if [[ $CODEGEN == 1 ]]; then
  : >"$CG_JSONL"
  if [[ $TIME == 0 ]]; then
    step "Pinocchio code generation: generate, compile (-O3 -march=native), check"
    for m in "${MODELS[@]}"; do run_cg "$(basename "$m" .toml)" --check-only; done
  fi
fi

# 5. Timing: Pinocchio, then ours, then the table.
if [[ $TIME == 1 ]]; then
  [[ $CHECK == 1 ]] || { step "building examples/timing"; build_timing; }
  # Arm by arm, Pinocchio, its code generation (--codegen), then ours, so that all see
  # about the same machine load.
  step "timing Pinocchio $PIN_VERSION$([[ $CODEGEN == 1 ]] && echo " (plain and code-generated)") and robot-sim (${BATCHES} batches of ~${TARGET_MS} ms per figure)"
  : >"$BUILD/results/pinocchio.jsonl"
  : >"$BUILD/results/robot-sim.jsonl"
  for m in "${MODELS[@]}"; do
    name="$(basename "$m" .toml)"
    "$BIN" time "$BUILD/models/$name.txt" "$TARGET_MS" "$BATCHES" | tee -a "$BUILD/results/pinocchio.jsonl"
    [[ $CODEGEN == 1 ]] && run_cg "$name"
    "$TIMING_BIN" --target-ms "$TARGET_MS" --batches "$BATCHES" \
      --arms "$name" | tee -a "$BUILD/results/robot-sim.jsonl"
  done
  TABLE_ARGS=("$BUILD/results/pinocchio.jsonl" "$BUILD/results/robot-sim.jsonl")
  [[ $CODEGEN == 1 ]] && TABLE_ARGS+=(--cg "$CG_JSONL")
  [[ -f "$BUILD/results/ours-build.json" ]] && TABLE_ARGS+=(--our-build "$BUILD/results/ours-build.json")
  step "results (also in build/results/table.md; min over batches: build/results/table-min.md)"
  "$VPY" "$HERE/table.py" "${TABLE_ARGS[@]}" --markdown "$BUILD/results/table.md"
  "$VPY" "$HERE/table.py" --stat min "${TABLE_ARGS[@]}" \
    --markdown "$BUILD/results/table-min.md" >/dev/null
fi
