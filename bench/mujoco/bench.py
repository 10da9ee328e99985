"""bench/mujoco driver: robot-sim simulate against MuJoCo's mj_step (run it through run.sh).

For each arm it prepares the URDF (prep.py), checks that robot-sim and MuJoCo integrate
the same trajectory over 1 s (RK4, dt = 1e-3, zero torque, qd0 = 0, no friction, contacts
and joint limits off), then times both, alternating arm by arm for --reps rounds:

- MuJoCo: mj_timer (C) runs 2 x --batches batches of mj_step loops, each about --target-ms ms,
  and reports the thread CPU time per step of each; the figure is the median over all
  batches of all rounds.
- robot-sim: the whole process, CPU time (user + sys of the child, from getrusage), of a
  --duration s run (--output-every 100000) minus that of a 1-step run, divided by the
  step count difference; the figure is the median over the rounds.

MuJoCo's batches of a round run just before and just after robot-sim's long run. The ratio
is robot-sim / MuJoCo, the median of the rounds' ratios (each round's robot-sim figure over
that round's MuJoCo median), so that a drift in the machine's speed cancels; the table
gives the rounds' range too.
"""
import argparse
import csv
import json
import os
import resource
import shutil
import statistics
import subprocess
import sys
import time

import prep

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(os.path.dirname(HERE))

# name, robot-sim model (None: the built-in lecture arm), --tip, MuJoCo's joints to fix,
# q0 (inside every joint's range), extra robot-sim flags, MuJoCo model (None: from the URDF),
# run_scale: robot-sim's long run is run_scale * --duration (the 2R's 100 s run takes some
# 50 ms of CPU, too close to the accounting's granularity: it runs 1000 s)
ARMS = [
    dict(name="planar_2r", label="lecture 2R (built-in)", src=None, tip=None, fix=[],
         q0=[-0.5, 1.2],
         extra=["--set", "b1=0", "--set", "b2=0", "--set", "c1=0", "--set", "c2=0"],
         mjcf=os.path.join(HERE, "planar_2r.xml"), run_scale=10),
    dict(name="ur5", label="UR5", src="examples/urdf/ur5_robot.urdf", tip=None, fix=[],
         q0=[0.3, -0.5, 0.7, -0.4, 0.6, 0.2], extra=[], mjcf=None),
    dict(name="panda", label="Panda (to panda_hand)", src="examples/urdf/panda.urdf",
         tip="panda_hand", fix=["panda_finger_joint1", "panda_finger_joint2"],
         q0=[0.3, -0.4, 0.5, -1.8, 0.6, 1.5, 0.7], extra=[], mjcf=None),
    dict(name="xarm7", label="xArm7", src="examples/urdf/xarm7.urdf", tip=None, fix=[],
         q0=[0.3, -0.4, 0.5, 1.0, 0.6, 0.8, 0.7], extra=[], mjcf=None),
]


def log(*a):
    print(*a, file=sys.stderr, flush=True)


def run_cpu(cmd, **kw):
    """Run cmd to completion; return (user + sys CPU seconds of the child, stdout)."""
    before = resource.getrusage(resource.RUSAGE_CHILDREN)
    p = subprocess.run(cmd, stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True, **kw)
    after = resource.getrusage(resource.RUSAGE_CHILDREN)
    if p.returncode != 0:
        raise SystemExit("command failed (%d): %s\n%s" % (p.returncode, " ".join(cmd), p.stdout))
    cpu = (after.ru_utime - before.ru_utime) + (after.ru_stime - before.ru_stime)
    return cpu, p.stdout


def fmt_list(xs):
    return ",".join(repr(float(x)) for x in xs)


class Arm:
    def __init__(self, spec, args):
        self.__dict__.update(spec)
        self.args = args
        self.dir = os.path.join(args.work, self.name)
        os.makedirs(self.dir, exist_ok=True)
        if self.src:
            text = open(os.path.join(ROOT, self.src)).read()
            stripped = prep.strip(text)
            self.rs_model = os.path.join(self.dir, self.name + ".urdf")
            self.mj_model = os.path.join(self.dir, self.name + ".mujoco.urdf")
            open(self.rs_model, "w").write(stripped)
            open(self.mj_model, "w").write(
                prep.for_mujoco(stripped, self.fix, fusestatic=not args.keep_bodies))
        else:
            self.rs_model = None
            self.mj_model = self.mjcf
        self.n = len(self.q0)
        self.duration = args.duration * spec.get("run_scale", 1)

    def rs_cmd(self, duration, out, every):
        cmd = [self.args.bin, "simulate"]
        if self.rs_model:
            cmd.append(self.rs_model)
        if self.tip:
            cmd += ["--tip", self.tip]
        cmd += ["--integrator", "rk4", "--dt", "1e-3", "--duration", repr(duration),
                "--q0", fmt_list(self.q0), "--qd0", fmt_list([0] * self.n),
                "--limits", "report", "--no-plots", "--out", os.path.join(self.dir, out),
                "--output-every", str(every)] + self.extra
        return cmd

    def mj_cmd(self, check_steps, batches):
        return [self.args.mj_timer, self.mj_model, "--q0", fmt_list(self.q0),
                "--check-steps", str(check_steps), "--sample-every", "100",
                "--batches", str(batches), "--target-ms", str(self.args.target_ms)]

    # -- the trajectory check ------------------------------------------------------------
    def check(self):
        _, out = run_cpu(self.mj_cmd(1000, 0))
        mj = parse_mj(out)
        if mj["nq"] != self.n:
            raise SystemExit("%s: MuJoCo has nq = %d, robot-sim's q0 has %d values"
                             % (self.name, mj["nq"], self.n))
        self.mj_info = mj
        _, rs_out = run_cpu(self.rs_cmd(1.0, "check", 100))
        summary = json.load(open(os.path.join(self.dir, "check", "summary.json")))
        rs_joints = summary["joints"]
        if rs_joints != mj["joints"]:
            raise SystemExit("%s: joint order differs: robot-sim %s, MuJoCo %s"
                             % (self.name, rs_joints, mj["joints"]))
        rows = list(csv.DictReader(open(os.path.join(self.dir, "check", "trajectory.csv"))))
        rs = {}
        for r in rows:
            step = round(float(r["t"]) * 1000)
            rs[step] = ([float(r["q%d" % (i + 1)]) for i in range(self.n)],
                        [float(r["qd%d" % (i + 1)]) for i in range(self.n)])
        n = self.n
        dq_max = dqd_max = 0.0
        for step, state in mj["samples"].items():
            if step not in rs:
                raise SystemExit("%s: robot-sim's trajectory has no sample at step %d" % (self.name, step))
            q, qd = rs[step]
            dq = max(abs(a - b) for a, b in zip(q, state[:n]))
            dqd = max(abs(a - b) for a, b in zip(qd, state[n:]))
            dq_max, dqd_max = max(dq_max, dq), max(dqd_max, dqd)
            if step == 1000:
                self.dq_end, self.dqd_end = dq, dqd
                self.q_end = q
        self.dq_max, self.dqd_max = dq_max, dqd_max
        self.rs_joints = rs_joints
        log("  %-22s joints %s" % (self.label, ", ".join(mj["joints"])))
        rs_mass = self.rs_mass()
        log("  %-22s MuJoCo: %d bodies, %.7g kg off the world body%s; dof sums: %s"
            % ("", mj["nbody"], mj["mass"],
               "" if rs_mass is None else " (robot-sim's links: %.7g kg)" % rs_mass, mj["dof_sums"]))
        log("  %-22s |q diff| max over 1 s %.2e rad (at 1 s %.2e), |qd diff| max %.2e rad/s"
            % ("", dq_max, self.dq_end, dqd_max))

    def rs_mass(self):
        """The sum of robot-sim's link masses (`models FILE`: a URDF's `<link>_mass` parameters)."""
        if not self.rs_model:
            return None
        cmd = [self.args.bin, "models", self.rs_model] + (["--tip", self.tip] if self.tip else [])
        _, out = run_cpu(cmd)
        total = 0.0
        for line in out.splitlines():
            f = line.split()
            if len(f) >= 3 and f[0].endswith("_mass") and f[1] == "=":
                total += float(f[2])
        return total

    # -- timing --------------------------------------------------------------------------
    def time_round(self):
        """MuJoCo's batches just before and just after robot-sim's long run, so that both
        sides of a round see the same machine."""
        steps_long = round(self.duration / 1e-3)
        before = parse_mj(run_cpu(self.mj_cmd(0, self.args.batches))[1])["batch_cpu_ns"]
        t_long, _ = run_cpu(self.rs_cmd(self.duration, "long", 100000))
        after = parse_mj(run_cpu(self.mj_cmd(0, self.args.batches))[1])["batch_cpu_ns"]
        t_short, _ = run_cpu(self.rs_cmd(1e-3, "short", 100000))
        rs_ns = (t_long - t_short) / (steps_long - 1) * 1e9
        return before + after, rs_ns, t_long, t_short


def parse_mj(out):
    r = dict(joints=[], samples={}, batch_cpu_ns=[], batch_wall_ns=[])
    for line in out.splitlines():
        f = line.split()
        if not f:
            continue
        k = f[0]
        if k == "mujoco":
            r["version"] = f[1]
        elif k in ("nq", "nv", "nbody", "ngeom"):
            r[k] = int(f[1])
        elif k == "joint":
            r["joints"].append(f[1])
        elif k == "mass":
            r["mass"] = float(f[1])
        elif k == "dof_sums":
            r["dof_sums"] = " ".join(f[1:])
        elif k == "sample":
            r["samples"][int(f[1])] = [float(x) for x in f[2:]]
        elif k == "batch":
            steps = int(f[1])
            r["batch_cpu_ns"].append(float(f[2]) / steps)
            r["batch_wall_ns"].append(float(f[3]) / steps)
        elif k == "warnings":
            r["warnings"] = int(f[1])
        elif k.startswith("mj_timer"):
            log(line)
    if r.get("warnings"):
        log("MuJoCo reported %d warnings" % r["warnings"])
    return r


def loadavg():
    return "%.1f" % os.getloadavg()[0]


def machine():
    model = "?"
    try:
        for line in open("/proc/cpuinfo"):
            if line.startswith("model name"):
                model = line.split(":", 1)[1].strip()
                break
    except OSError:
        pass
    return "%d x %s" % (os.cpu_count() or 0, model)


def fmt_ns(x):
    return "%.0f" % x if x >= 100 else "%.1f" % x


def main():
    ap = argparse.ArgumentParser(description=__doc__, formatter_class=argparse.RawDescriptionHelpFormatter)
    ap.add_argument("--bin", required=True, help="the robot-sim binary")
    ap.add_argument("--mj-timer", required=True)
    ap.add_argument("--work", required=True, help="folder for the prepared files and the runs")
    ap.add_argument("--arms", default=",".join(a["name"] for a in ARMS))
    ap.add_argument("--reps", type=int, default=5, help="timing rounds (default 5)")
    ap.add_argument("--batches", type=int, default=3,
                    help="MuJoCo batches before and again after robot-sim's run, per round (default 3)")
    ap.add_argument("--target-ms", type=float, default=50, help="length of one MuJoCo batch (default 50)")
    ap.add_argument("--duration", type=float, default=100.0, help="robot-sim's long run, s (default 100)")
    ap.add_argument("--tol", type=float, default=1e-9, help="largest |q diff| accepted, rad (default 1e-9)")
    ap.add_argument("--keep-bodies", action="store_true",
                    help="MuJoCo: keep the bodies behind fixed joints (fusestatic=\"false\")"
                         " instead of fusing them into their parents")
    ap.add_argument("--check-only", action="store_true")
    args = ap.parse_args()

    load0 = loadavg()
    names = args.arms.split(",")
    specs = {a["name"]: a for a in ARMS}
    for n in names:
        if n not in specs:
            raise SystemExit("unknown arm %r (have %s)" % (n, ", ".join(specs)))
    shutil.rmtree(args.work, ignore_errors=True)
    arms = [Arm(specs[n], args) for n in names]

    log("== trajectory check: 1 s, RK4, dt = 1e-3, zero torque, q every 0.1 s")
    bad = []
    for a in arms:
        a.check()
        if not (a.dq_max <= args.tol):
            bad.append(a.label)

    results = {a.name: dict(mj=[], rs=[], ratio=[]) for a in arms}
    if not args.check_only:
        log("== timing: %d rounds; MuJoCo 2 x %d batches of ~%g ms each; robot-sim's long run minus"
            " a 1-step run" % (args.reps, args.batches, args.target_ms))
        for rep in range(args.reps):
            for a in arms:
                mj_batches, rs_ns, t_long, t_short = a.time_round()
                mj_med = statistics.median(mj_batches)
                r = results[a.name]
                r["mj"] += mj_batches
                r["rs"].append(rs_ns)
                r["ratio"].append(rs_ns / mj_med)
                log("  round %d %-22s MuJoCo %7s ns/step   robot-sim %7s ns/step (%.3f s - %.3f s)"
                    "   ratio %.2f" % (rep + 1, a.label, fmt_ns(mj_med), fmt_ns(rs_ns), t_long,
                                        t_short, rs_ns / mj_med))

    version = arms[0].mj_info.get("version", "?")
    print()
    print("robot-sim simulate (whole process, CPU time) against MuJoCo %s mj_step (C);" % version)
    print("RK4, dt = 1e-3 s, zero torque, no friction/damping, contacts and joint limits off;")
    print("MuJoCo's URDF compiler with fusestatic=\"%s\"." % ("false" if args.keep_bodies else "true"))
    print("robot-sim: %s" % args.bin)
    print("%s; %s; load average %s at the start, %s at the end"
          % (time.strftime("%Y-%m-%d %H:%M %Z"), machine(), load0, loadavg()))
    print()
    hdr = ["arm", "joints", "MuJoCo ns/step", "robot-sim ns/step", "ratio", "ratio min-max",
           "max |q diff| 1 s",
           "|q diff| at 1 s", "max |qd diff| 1 s"]
    rows = []
    for a in arms:
        r = results[a.name]
        if r["mj"]:
            mj = fmt_ns(statistics.median(r["mj"]))
            rs = fmt_ns(statistics.median(r["rs"]))
            ratio = "%.2f" % statistics.median(r["ratio"])
            spread = "%.2f-%.2f" % (min(r["ratio"]), max(r["ratio"]))
        else:
            mj = rs = ratio = spread = "-"
        rows.append([a.label, str(a.n), mj, rs, ratio, spread, "%.1e" % a.dq_max, "%.1e" % a.dq_end,
                     "%.1e" % a.dqd_max])
    widths = [max(len(h), *(len(r[i]) for r in rows)) for i, h in enumerate(hdr)]
    line = lambda cells: "  ".join(c.ljust(w) if i == 0 else c.rjust(w)
                                   for i, (c, w) in enumerate(zip(cells, widths)))
    print(line(hdr))
    print(line(["-" * w for w in widths]))
    for r in rows:
        print(line(r))
    print()
    if not args.check_only:
        print_timing_notes(args, arms)
    print("q diff: robot-sim's trajectory.csv against MuJoCo's qpos every 0.1 s of the first second.")
    if bad:
        print("TRAJECTORIES DIFFER (max |q diff| > %g rad): %s" % (args.tol, ", ".join(bad)))
        sys.exit(1)


def print_timing_notes(args, arms):
    print("ratio = robot-sim / MuJoCo (median of the rounds' ratios; > 1: MuJoCo is faster).")
    print("MuJoCo: median thread CPU time per step over %d batches (per round %d just before and"
          " %d just after robot-sim's run, each ~%g ms)."
          % (2 * args.reps * args.batches, args.batches, args.batches, args.target_ms))
    print("robot-sim: median over %d rounds of (CPU of a T s run - CPU of a 1-step run) / (T/dt - 1),"
          % args.reps)
    print("  T = %s." % ", ".join("%g s (%s)" % (a.duration, a.label) for a in arms))


if __name__ == "__main__":
    main()
