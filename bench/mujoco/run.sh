#!/usr/bin/env bash
# robot-sim simulate against MuJoCo's mj_step: the same arms, the same trajectory, the
# time per step of each, side by side (BENCHMARKS.md, "robot-sim simulate against MuJoCo
# mj_step").
#
# Usage: bench/mujoco/run.sh [--bin PATH] [options of bench.py]
#   --bin PATH       the robot-sim binary to time (default: $ROBOT_SIM, else
#                    target/release/robot-sim; relative paths are from the repository root)
#   --arms LIST      planar_2r,ur5,panda,xarm7 (the default: all four)
#   --reps N         timing rounds, the arms in turn each round (default 5)
#   --batches N      MuJoCo batches before and after robot-sim's run, per round (default 3),
#                    each --target-ms long (default 50)
#   --duration S     robot-sim's long run, s (default 100; the 2R runs 10x that)
#   --check-only     only check the trajectories
#   --keep-bodies    MuJoCo: fusestatic="false" (every URDF link its own body)
#   --rebuild        rebuild mj_timer even if it is up to date
# Environment: ROBOT_SIM, MUJOCO_SPEC (default "mujoco>=4,<5"), PYTHON (default python3),
# CC (default cc).
#
# What it does (everything it makes goes into bench/mujoco/.venv and bench/mujoco/build,
# both gitignored; the network only for PyPI, the first time):
#  1. python3 -m venv .venv; pip install mujoco. The wheel ships libmujoco.so.* and
#     include/mujoco/*.h inside the installed package.
#  2. cc -O3 -march=native mj_timer.c against them (rpath to the package's folder).
#  3. bench.py: strips the shipped URDFs (prep.py: only <link> and <joint> kept, without
#     <visual>, <collision>, <dynamics>), gives robot-sim the stripped file and MuJoCo the
#     same file plus a <mujoco><compiler/> element that keeps the inertias as they are and
#     fuses bodies behind fixed joints into their parents, as robot-sim lumps them
#     (--keep-bodies: keep them); for the Panda its two finger joints are fixed on MuJoCo's
#     side (robot-sim, with --tip panda_hand, holds them at zero and lumps the fingers onto
#     the hand); the lecture
#     arm is robot-sim's built-in model against planar_2r.xml. It checks both integrate the
#     same trajectory (q and qd every 0.1 s of 1 s, RK4, dt = 1e-3, zero torque), then
#     times them alternately and prints a table: MuJoCo's median thread CPU time per
#     mj_step (C), robot-sim's per step as a whole process (CPU of a 100 s run minus a
#     1-step run, over the step count), the ratio, the trajectories' differences.
#     It exits 1 if a trajectory differs by more than --tol (1e-9 rad).
set -euo pipefail

HERE="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
ROOT="$(cd "$HERE/../.." && pwd)"
VENV="$HERE/.venv"
BUILD="$HERE/build"
PY="${PYTHON:-python3}"
CC="${CC:-cc}"
MUJOCO_SPEC="${MUJOCO_SPEC:-mujoco>=4,<5}"
BIN="${ROBOT_SIM:-target/release/robot-sim}"
REBUILD=0
ARGS=()
while [[ $# -gt 0 ]]; do
  case "$1" in
    --bin) BIN="$2"; shift ;;
    --rebuild) REBUILD=1 ;;
    -h|--help) sed -n '2,37p' "$0"; exit 0 ;;
    *) ARGS+=("$1") ;;
  esac
  shift
done
cd "$ROOT"
[[ "$BIN" == /* ]] || BIN="$ROOT/$BIN"
[[ -x "$BIN" ]] || { echo "run.sh: no robot-sim binary at $BIN (cargo build --release, or --bin PATH)" >&2; exit 2; }

step() { printf '== %s\n' "$*" >&2; }

# 1. MuJoCo from PyPI.
if [[ ! -x "$VENV/bin/python" ]]; then
  step "venv: $VENV"
  "$PY" -m venv "$VENV"
fi
if ! "$VENV/bin/python" -c "import mujoco" 2>/dev/null; then
  step "pip install $MUJOCO_SPEC"
  "$VENV/bin/pip" install --quiet "$MUJOCO_SPEC"
fi
PKG="$("$VENV/bin/python" -c 'import mujoco, os; print(os.path.dirname(mujoco.__file__))')"
VERSION="$("$VENV/bin/python" -c 'import mujoco; print(mujoco.__version__)')"
LIB="$(ls "$PKG"/libmujoco.so* 2>/dev/null | head -n 1)"
[[ -f "$PKG/include/mujoco/mujoco.h" && -n "$LIB" ]] || {
  echo "run.sh: no include/mujoco/mujoco.h or libmujoco.so* in $PKG" >&2; exit 1; }

# 2. The C timer.
mkdir -p "$BUILD"
TIMER="$BUILD/mj_timer"
if [[ $REBUILD == 1 || ! -x "$TIMER" || "$HERE/mj_timer.c" -nt "$TIMER" || "$LIB" -nt "$TIMER" ]]; then
  step "cc -O3 -march=native mj_timer.c (MuJoCo $VERSION, $LIB)"
  "$CC" -O3 -march=native -I"$PKG/include" "$HERE/mj_timer.c" "$LIB" -Wl,-rpath,"$PKG" -lm -o "$TIMER"
fi

# 3. Check and time.
step "MuJoCo $VERSION; robot-sim $BIN ($("$BIN" --version 2>/dev/null || echo '?'))"
exec "$VENV/bin/python" "$HERE/bench.py" --bin "$BIN" --mj-timer "$TIMER" --work "$BUILD/work" ${ARGS[@]+"${ARGS[@]}"}
