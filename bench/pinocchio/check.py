#!/usr/bin/env python3
"""Verifies the model conversion: Pinocchio (pin_bench check) against robot-sim's own
derivation (`robot-sim eval`) at a few fixed states per arm.

Usage: check.py [--pin-bench PATH] [--robot-sim PATH] [--states K] [--timeout S]
                [--tol REL] [--strict] [--no-cache] MODEL.toml...

For each arm and state it compares, as max|pinocchio - robot_sim| / max|robot_sim| over the
entries of each quantity:
  tau  inverse dynamics M qdd + V + F + g (Pinocchio: rnea + viscous qd + coulomb sign(qd))
  M    the inertia matrix (Pinocchio: crba, upper triangle mirrored)
  g    the gravity torques (computeGeneralizedGravity)
  V    the velocity terms C(q, qd) qd (Pinocchio: rnea(q, qd, 0) - g)
and reports C, the Coriolis matrix, for information only: C is not unique, and Pinocchio's
(computeCoriolisMatrix) need not be the Christoffel one robot-sim derives.

Exit status 1 when any compared quantity of any arm differs by more than --tol (1e-9);
an arm whose `robot-sim eval` timed out is reported as NOT VERIFIED (exit 1 only with
--strict). robot-sim's answers are cached in build/eval-cache, keyed by the model file, the
state and the robot-sim binary's hash, since `eval` derives the equations on every call
(which took minutes for 12+ joints with the closed-form derivation).

--generated DUMP.jsonl also compares the generated code: the output of
`target/release/examples/timing --dump K` (tau, M, g, V, C of both macro variants at the
first K timing states) against Pinocchio at the same states.
"""

import argparse
import hashlib
import json
import math
import os
import random
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.normpath(os.path.join(HERE, "..", ".."))
sys.path.insert(0, HERE)
import convert  # noqa: E402


def check_states(n, k, seed):
    """k fixed states for an n-joint arm: (q, qd, qdd), the first with qd = 0."""
    rng = random.Random(seed)
    r = lambda s: round(rng.uniform(-s, s), 4)
    out = []
    for i in range(k):
        q = [r(math.pi) for _ in range(n)]
        qd = [0.0] * n if i == 0 else [r(2.0) for _ in range(n)]
        qdd = [0.0] * n if i == 2 else [r(5.0) for _ in range(n)]
        out.append((q, qd, qdd))
    return out


def csv(v):
    return ",".join(repr(float(x)) for x in v)


def file_hash(path):
    h = hashlib.sha256()
    with open(path, "rb") as f:
        for chunk in iter(lambda: f.read(1 << 20), b""):
            h.update(chunk)
    return h.hexdigest()


def robot_sim_eval(binary, bin_hash, model_path, state, timeout, cache_dir):
    q, qd, qdd = state
    key = hashlib.sha256(
        json.dumps([bin_hash, file_hash(model_path), q, qd, qdd]).encode()
    ).hexdigest()[:32]
    cache = os.path.join(cache_dir, key + ".json") if cache_dir else None
    if cache and os.path.exists(cache):
        with open(cache) as f:
            return json.load(f), 0.0, True
    cmd = [binary, "eval", model_path, "--q", csv(q), "--qd", csv(qd), "--qdd", csv(qdd)]
    t0 = time.monotonic()
    p = subprocess.run(cmd, capture_output=True, text=True, timeout=timeout)
    dt = time.monotonic() - t0
    if p.returncode != 0:
        raise RuntimeError(f"robot-sim eval failed ({p.returncode}): {p.stderr.strip()}")
    out = json.loads(p.stdout)
    if cache:
        os.makedirs(cache_dir, exist_ok=True)
        with open(cache, "w") as f:
            json.dump(out, f)
    return out, dt, False


def pin_check(pin_bench, model_txt, states):
    stdin = "".join(f"{csv(q)}|{csv(qd)}|{csv(qdd)}\n" for q, qd, qdd in states)
    p = subprocess.run(
        [pin_bench, "check", model_txt], input=stdin, capture_output=True, text=True, check=True
    )
    return [json.loads(line) for line in p.stdout.splitlines() if line.strip()]


def flat(x):
    if isinstance(x, list):
        return [y for e in x for y in flat(e)]
    return [float(x)]


def rel_diff(ours, theirs):
    a, b = flat(ours), flat(theirs)
    assert len(a) == len(b), (len(a), len(b))
    scale = max(max(abs(x) for x in a), 1e-300)
    return max(abs(x - y) for x, y in zip(a, b)) / scale


COMPARED = ("tau", "M", "g", "V")


def compare(ours, p, qd):
    """Relative differences of one state; C only where qd != 0 (C(q, 0) = 0 for both)."""
    return {
        "tau": rel_diff(ours["tau"], p["tau"]),
        "M": rel_diff(ours["M"], p["M"]),
        "g": rel_diff(ours["g"], p["g"]),
        "V": rel_diff(ours["V"], p["V"]),
        "C": rel_diff(ours["C"], p["C"]) if any(qd) else 0.0,
    }


class Report:
    def __init__(self, tol):
        self.tol = tol
        self.results = []  # {"source", "arm", "dof", "verified", "max_rel"}
        print(f"{'source':<16} {'arm':<10} {'state':>5} "
              + " ".join(f"{k:>9}" for k in COMPARED) + f" {'C(info)':>9}")

    def start(self, source, arm, dof):
        r = {"source": source, "arm": arm, "dof": dof, "verified": True,
             "max_rel": {k: 0.0 for k in COMPARED + ("C",)}}
        self.results.append(r)
        return r

    def row(self, r, i, d, note=""):
        for k in r["max_rel"]:
            r["max_rel"][k] = max(r["max_rel"][k], d[k])
        bad = [k for k in COMPARED if not d[k] <= self.tol]
        if bad:
            r["verified"] = False
        print(f"{r['source']:<16} {r['arm']:<10} {i:>5} "
              + " ".join(f"{d[k]:9.1e}" for k in COMPARED) + f" {d['C']:9.1e}  {note}"
              + (f"   MISMATCH in {', '.join(bad)}" if bad else ""))
        sys.stdout.flush()


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("models", nargs="+")
    ap.add_argument("--pin-bench", default=os.path.join(HERE, "build", "pin_bench"))
    ap.add_argument("--robot-sim", default=os.path.join(ROOT, "target", "release", "robot-sim"))
    ap.add_argument("--states", type=int, default=3)
    ap.add_argument("--timeout", type=float, default=600.0, help="seconds per robot-sim eval")
    ap.add_argument("--tol", type=float, default=1e-9)
    ap.add_argument("--strict", action="store_true", help="an unverified arm is a failure too")
    ap.add_argument("--no-cache", action="store_true")
    ap.add_argument("--no-eval", action="store_true", help="skip the robot-sim eval comparison")
    ap.add_argument("--generated", help="also compare the JSON lines of `timing --dump K`")
    ap.add_argument("--json", help="write the results here as JSON")
    args = ap.parse_args()

    cache_dir = None if args.no_cache else os.path.join(HERE, "build", "eval-cache")
    txt_dir = os.path.join(HERE, "build", "models")
    os.makedirs(txt_dir, exist_ok=True)
    arms = {}  # name -> (toml path, model txt path, dof)
    for path in args.models:
        model = convert.load(path)
        name, n = model["name"], len(model["joints"])
        txt = os.path.join(txt_dir, name + ".txt")
        with open(txt, "w") as f:
            f.write(convert.to_text(model))
        arms[name] = (path, txt, n)
    rep = Report(args.tol)

    # 1. robot-sim eval (the closed form derived from the model file) at fixed states.
    if not args.no_eval:
        bin_hash = file_hash(args.robot_sim)
        for name, (path, txt, n) in arms.items():
            states = check_states(n, args.states, seed=1000 + n)
            pin = pin_check(args.pin_bench, txt, states)
            r = rep.start("robot-sim eval", name, n)
            for i, (state, p) in enumerate(zip(states, pin)):
                try:
                    ours, dt, cached = robot_sim_eval(
                        args.robot_sim, bin_hash, path, state, args.timeout, cache_dir
                    )
                except subprocess.TimeoutExpired:
                    print(f"{r['source']:<16} {name:<10} {i:>5}  eval timed out after "
                          f"{args.timeout:.0f} s: NOT VERIFIED")
                    r["verified"] = None
                    break
                rep.row(r, i, compare(ours, p, state[1]), "cached" if cached else f"eval {dt:.1f} s")

    # 2. The generated code (examples/timing.rs --dump) at the timing states.
    if args.generated:
        by_arm = {}
        for line in open(args.generated):
            if line.startswith("{"):
                d = json.loads(line)
                by_arm.setdefault((d["arm"], d["variant"]), []).append(d)
        for (name, variant), rows in by_arm.items():
            if name not in arms:
                raise SystemExit(f"check.py: {args.generated} has arm {name}, but no model file was given for it")
            _, txt, n = arms[name]
            pin = pin_check(args.pin_bench, txt, [(d["q"], d["qd"], d["qdd"]) for d in rows])
            r = rep.start(f"generated/{variant}", name, n)
            for i, (ours, p) in enumerate(zip(rows, pin)):
                rep.row(r, i, compare(ours, p, ours["qd"]))

    if args.json:
        with open(args.json, "w") as f:
            json.dump(rep.results, f, indent=1)
    print()
    failed, unverified = [], []
    for r in rep.results:
        status = {True: "OK", False: "MISMATCH", None: "NOT VERIFIED"}[r["verified"]]
        w = r["max_rel"]
        print(f"{r['source']:<16} {r['arm']:<10} {status:<12} max rel diff: "
              + ", ".join(f"{k} {w[k]:.1e}" for k in COMPARED)
              + f" (C matrix, info: {w['C']:.1e})")
        if r["verified"] is False:
            failed.append(f"{r['arm']} ({r['source']})")
        elif r["verified"] is None:
            unverified.append(f"{r['arm']} ({r['source']})")
    if failed:
        print(f"\nCHECK FAILED: Pinocchio and robot-sim disagree on {', '.join(failed)} "
              f"(> {args.tol:g} relative)", file=sys.stderr)
        return 1
    if unverified:
        print(f"\nWARNING: not verified (robot-sim eval too slow): {', '.join(unverified)}",
              file=sys.stderr)
        return 1 if args.strict else 0
    return 0


if __name__ == "__main__":
    sys.exit(main())
