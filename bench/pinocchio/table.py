#!/usr/bin/env python3
"""Joins the JSON lines of pin_bench (Pinocchio), pin_cg_bench (Pinocchio's code generation
with CppADCodeGen, optional) and examples/timing.rs (robot-sim) into one table per arm: the
median ns per call of each, and the ratios theirs / ours (> 1: ours is faster). With --cg,
also a table of the code generation's generate + compile times and its agreement with plain
Pinocchio, and the issue's goals, met or not.

Usage: table.py PINOCCHIO.jsonl ROBOT_SIM.jsonl [--cg PINOCCHIO_CG.jsonl]
                [--our-build OURS_BUILD.json] [--stat median|min] [--markdown OUT.md]
"""

import argparse
import json
import sys

ALGOS = [
    ("fd", "forward dynamics (aba | forward_dynamics)"),
    ("id", "inverse dynamics (rnea | inverse_dynamics)"),
    ("M", "inertia matrix (crba | mass_matrix)"),
    ("C", "Coriolis matrix (computeCoriolisMatrix | coriolis_matrix)"),
    ("rk4", "one RK4 step, dt = 1e-3 (4 aba | integrate::rk4_step)"),
]
ARM_ORDER = ["planar_2r", "planar_3r", "puma560", "panda", "chain12", "chain20"]

# The goals: (against, arms, calls, minimum ratio), against "cg" = Pinocchio +
# CppADCodeGen called directly, "pin" = plain Pinocchio. A ratio is their ns / our ns.
GOALS = [
    ("cg", ["planar_2r", "puma560", "panda"], ["fd", "id", "M"], 2.0),
    ("cg", ["chain12", "chain20"], ["fd", "id", "M"], 1.5),
    ("pin", ["planar_2r"], ["fd"], 20.0),
    ("pin", ["planar_2r"], ["id"], 15.0),
    ("pin", ["planar_2r"], ["rk4"], 15.0),
    ("pin", ["chain20"], ["C", "M"], 3.0),
]
AGAINST = {"cg": "Pinocchio+CppADCodeGen (direct)", "pin": "plain Pinocchio"}


def read(path):
    out = []
    with open(path) as f:
        for line in f:
            line = line.strip()
            if line.startswith("{"):
                out.append(json.loads(line))
    return out


def fmt_ns(x):
    if x is None:
        return "-"
    if x >= 1e5:
        return f"{x / 1e3:.0f} us"
    if x >= 1e4:
        return f"{x / 1e3:.1f} us"
    if x >= 1e3:
        return f"{x / 1e3:.2f} us"
    return f"{x:.1f} ns"


def ratio(a, b):
    if a is None or b is None or b == 0:
        return None
    return a / b


def fmt_ratio(r):
    if r is None:
        return "-"
    return f"{r:.1f}x" if r >= 10 else f"{r:.2f}x"


def fmt_s(x):
    return f"{x:.2f} s" if x < 10 else f"{x:.1f} s"


def md_table(header, rows):
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    lines += ["| " + " | ".join(r) + " |" for r in rows]
    return lines


def timing_table(t, dof, arms, pin_version, with_cg):
    header = ["arm", "dof", "call", pin_version]
    if with_cg:
        header += ["pin+cg (direct)", "pin+cg (evalFunction)"]
    header += ["ours (params)", "ours (folded)", "pin/params", "pin/folded"]
    if with_cg:
        header += ["cg/params", "cg/folded"]
    rows = []
    for arm in arms:
        for algo, _ in ALGOS:
            get = lambda key: t.get((arm, algo, key))
            pin, cg, cge, par, fol = get("pin"), get("cg"), get("cg-eval"), get("params"), get("folded")
            if pin is None and par is None and fol is None and cg is None:
                continue
            cells = [arm, str(dof[arm]), algo, fmt_ns(pin)]
            if with_cg:
                cells += [fmt_ns(cg), fmt_ns(cge)]
            cells += [fmt_ns(par), fmt_ns(fol), fmt_ratio(ratio(pin, par)), fmt_ratio(ratio(pin, fol))]
            if with_cg:
                cells += [fmt_ratio(ratio(cg, par)), fmt_ratio(ratio(cg, fol))]
            rows.append(cells)
    return md_table(header, rows)


def build_table(builds, checks, dof, arms):
    """Generate + compile time per arm (and the agreement with plain Pinocchio)."""
    header = ["arm", "dof"]
    for fn in ("aba", "rnea", "crba"):
        header.append(f"{fn}: generate + gcc")
    header += ["total", "C source", "max rel diff vs plain Pinocchio (fd, id, M, rk4)"]
    rows = []
    for arm in arms:
        bs = {b["function"]: b for b in builds if b["arm"] == arm}
        if not bs:
            continue
        cells = [arm, str(dof[arm])]
        for fn in ("aba", "rnea", "crba"):
            b = bs.get(fn)
            if b is None:
                cells.append("-")
                continue
            gen = b["tape_s"] + b["source_s"] + b["load_s"]
            cells.append(f"{gen:.2f} + {b['compile_s']:.2f} s")
        cells.append(fmt_s(sum(b["total_s"] for b in bs.values())))
        kb = sum(b["source_bytes"] for b in bs.values()) / 1e3
        cells.append(f"{kb / 1e3:.1f} MB" if kb >= 1e3 else f"{kb:.0f} kB")
        c = checks.get(arm)
        if c is None:
            cells.append("-")
        else:
            m = c["max_rel"]
            cells.append(", ".join(f"{m[k]:.1e}" for k in ("fd", "id", "M", "rk4"))
                         + ("" if c["ok"] else " MISMATCH"))
        rows.append(cells)
    return md_table(header, rows)


def goals(t):
    header = ["goal", "arm", "call", "target", "params", "folded", "status"]
    rows = []
    for against, garms, calls, target in GOALS:
        for arm in garms:
            for algo in calls:
                theirs = t.get((arm, algo, against))
                rp = ratio(theirs, t.get((arm, algo, "params")))
                rf = ratio(theirs, t.get((arm, algo, "folded")))
                if rp is None and rf is None:
                    status = "- (no figure)"
                else:
                    okp, okf = rp is not None and rp >= target, rf is not None and rf >= target
                    status = ("**met**" if okp and okf else "met by params only" if okp
                              else "met by folded only" if okf else "not met")
                rows.append([f"vs {AGAINST[against]}", arm, algo, f">= {target:g}x",
                             fmt_ratio(rp), fmt_ratio(rf), status])
    return md_table(header, rows)


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("pinocchio")
    ap.add_argument("robot_sim")
    ap.add_argument("--cg", help="pin_cg_bench's JSON lines (Pinocchio + CppADCodeGen)")
    ap.add_argument("--our-build", help="run.sh's ours-build.json (our example's build time)")
    ap.add_argument("--markdown")
    ap.add_argument("--stat", choices=["median", "min"], default="median",
                    help="which figure of each timing to show (default: the median)")
    args = ap.parse_args()
    field = "ns" if args.stat == "median" else "min_ns"
    rows = read(args.pinocchio) + read(args.robot_sim)
    cg_rows = read(args.cg) if args.cg else []
    builds = [r for r in cg_rows if r.get("record") == "build"]
    checks = {r["arm"]: r for r in cg_rows if r.get("record") == "check"}
    rows += [r for r in cg_rows if "record" not in r]
    t = {}
    dof = {}
    pin_version = "pinocchio"
    cg_version = None
    for r in rows:
        if r["impl"] == "pinocchio":
            key = "pin"
            pin_version = r["variant"]
        elif r["impl"] == "pinocchio-cg":
            key = "cg" if r["variant"] == "direct" else "cg-eval"
        else:
            key = r["variant"]
        t[(r["arm"], r["algo"], key)] = r[field]
        dof[r["arm"]] = r["dof"]
    for b in builds:
        dof[b["arm"]] = b["dof"]
        cg_version = b["variant"]
    arms = [a for a in ARM_ORDER if a in dof] + sorted(a for a in dof if a not in ARM_ORDER)
    with_cg = bool(cg_rows)

    lines = timing_table(t, dof, arms, pin_version, with_cg)
    lines += ["", "calls: " + "; ".join(f"{a} = {d}" for a, d in ALGOS) + ".",
              f"{args.stat.capitalize()} ns per call over batches; a ratio is their ns / our ns: "
              "above 1, robot-sim is faster. Pinocchio's figures are frictionless (rnea/aba "
              "have no friction), ours include viscous + Coulomb friction; crba fills only "
              "the upper triangle of M."]
    if with_cg:
        lines += ["pin+cg: Pinocchio's CodeGenABA/CodeGenRNEA/CodeGenCRBA "
                  f"({pin_version}, {cg_version or 'CppADCodeGen'}), the generated C compiled "
                  "with gcc -O3 -march=native; direct = the generated `*_forward_zero` "
                  "function called on a pre-packed input array, evalFunction = through "
                  "Pinocchio's wrapper. No C for the Coriolis matrix (Pinocchio has no "
                  "code generator for it): `-`."]
        lines += ["", f"Goals ({args.stat} figures):", ""] + goals(t)
        lines += ["", "Pinocchio + CppADCodeGen: generation (taping, C source, load) + "
                  "compile (gcc -O3 -march=native) per function, in seconds:", ""]
        lines += build_table(builds, checks, dof, arms)
        if args.our_build:
            with open(args.our_build) as f:
                ob = json.load(f)
            what = ("the whole example (examples/timing.rs touched first: the macro's "
                    "expansion and rustc/LLVM of every arm, both variants, in one crate)"
                    if ob.get("touched") else
                    "only what this run had to rebuild" if ob.get("rebuilt") else
                    "nothing to rebuild (up to date): not a compile time; use --time-our-build")
            arms_note = "all six arms" if ob.get("big") else "planar_2r, planar_3r, puma560"
            lines += ["", f"robot-sim has no separate generation step: the `#[robot_sim::model]` "
                      f"macro's code is compiled with the crate that uses it. This run's "
                      f"`cargo build --release` of examples/timing ({arms_note}, params + "
                      f"folded): {ob['seconds']:.0f} s, {what}. robot-sim's run-time path (a model "
                      f"file compiled by its JIT, the closest analogue of generating and "
                      f"compiling C at run time) is timed per arm by the `jit_compile` bench "
                      f"(`cargo bench --bench arms`, BENCHMARKS.md)."]
    text = "\n".join(lines) + "\n"
    sys.stdout.write(text)
    if args.markdown:
        with open(args.markdown, "w") as f:
            f.write(text)
    missing = [a for a in arms if (a, "fd", "params") not in t]
    if missing:
        print(f"\n(no robot-sim timing for: {', '.join(missing)}: built without --cfg timing_big?)")
    return 0


if __name__ == "__main__":
    sys.exit(main())
