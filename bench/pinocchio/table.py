#!/usr/bin/env python3
"""Joins the JSON lines of pin_bench (Pinocchio) and examples/timing.rs (robot-sim) into one
table per arm: the median ns per call of each, and the ratios pinocchio / ours (> 1: ours is
faster).

Usage: table.py PINOCCHIO.jsonl ROBOT_SIM.jsonl [--markdown OUT.md]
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


def fmt_ratio(a, b):
    if a is None or b is None or b == 0:
        return "-"
    r = a / b
    return f"{r:.1f}x" if r >= 10 else f"{r:.2f}x"


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("pinocchio")
    ap.add_argument("robot_sim")
    ap.add_argument("--markdown")
    ap.add_argument("--stat", choices=["median", "min"], default="median",
                    help="which figure of each timing to show (default: the median)")
    args = ap.parse_args()
    field = "ns" if args.stat == "median" else "min_ns"
    rows = read(args.pinocchio) + read(args.robot_sim)
    t = {}
    dof = {}
    pin_version = "pinocchio"
    for r in rows:
        key = "pin" if r["impl"] == "pinocchio" else r["variant"]
        if r["impl"] == "pinocchio":
            pin_version = r["variant"]
        t[(r["arm"], r["algo"], key)] = r[field]
        dof[r["arm"]] = r["dof"]
    arms = [a for a in ARM_ORDER if a in dof] + sorted(a for a in dof if a not in ARM_ORDER)

    header = ["arm", "dof", "call", pin_version, "ours (params)", "ours (folded)",
              "pin/params", "pin/folded"]
    lines = ["| " + " | ".join(header) + " |", "|" + "---|" * len(header)]
    for arm in arms:
        for algo, _ in ALGOS:
            pin = t.get((arm, algo, "pin"))
            par = t.get((arm, algo, "params"))
            fol = t.get((arm, algo, "folded"))
            if pin is None and par is None and fol is None:
                continue
            cells = [arm, str(dof[arm]), algo, fmt_ns(pin), fmt_ns(par), fmt_ns(fol),
                     fmt_ratio(pin, par), fmt_ratio(pin, fol)]
            lines.append("| " + " | ".join(cells) + " |")
    legend = ["", "calls: " + "; ".join(f"{a} = {d}" for a, d in ALGOS),
              f"{args.stat.capitalize()} ns per call over batches; ratio > 1 means robot-sim is faster. "
              "Pinocchio's figures are frictionless (rnea/aba have no friction), ours include "
              "viscous + Coulomb friction; crba fills only the upper triangle of M."]
    text = "\n".join(lines + legend) + "\n"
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
