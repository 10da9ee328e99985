"""The constants of robot-trig/src/lib.rs, derived again (Python 3 with mpmath):

    python3 robot-trig/tools/trig_fit.py          # a few minutes

1. pi/2 = P1 + P2 + P3 + P4: P1, P2, P3 pi/2 and its rests truncated to multiples of 2^-32,
   2^-65, 2^-98; P4 the rest rounded to a double.
2. The closest a double x with 1 <= k = round(x 2/pi) < 2^20 comes to k pi/2: for each k the
   double nearest k pi/2 (exact integer arithmetic).
3. The kernels on |r| <= pi/4 + 2^-30, z = r^2:
       sin r = r - r z S(z),        the error relative to sin r is  r z / sin r * (S_true - S)
       cos r = 1 - z/2 + z^2 C(z),  the error relative to cos r is  z^2 / cos r * (C - C_true)
   S and C of degree 5, weighted minimax fits by Lawson's iteration on a grid, the
   coefficients rounded to doubles one at a time, lowest degree first, the others refitted
   each time so that the rounding of the leading ones is absorbed. Printed with the largest
   relative error of the rounded polynomial on the grid.
"""

from mpmath import mp, mpf, pi, floor, factorial, sin, cos, log, matrix, lu_solve, fabs

mp.prec = 200


def pieces():
    h = pi / 2
    p1 = floor(h * 2**32) / 2**32
    p2 = floor((h - p1) * 2**65) / 2**65
    p3 = floor((h - p1 - p2) * 2**98) / 2**98
    p4 = float(h - p1 - p2 - p3)
    for name, v in (("P1", p1), ("P2", p2), ("P3", p3), ("P4", p4)):
        assert name == "P4" or mpf(float(v)) == v
        print(f"const {name}: f64 = {float(v)!r}; // {float(v).hex()}")
    print("pi/2 - (P1 + P2 + P3 + P4) = 2^%.1f" % float(log(abs(h - p1 - p2 - p3 - mpf(p4)), 2)))


def closest_multiple(kmax=2**20 - 1):
    scale = 330
    half_pi = int(floor(pi / 2 * mpf(2) ** scale))
    best = None
    for k in range(1, kmax + 1):
        v = k * half_pi
        shift = v.bit_length() - 53
        lo = (v >> shift) << shift
        d = min(v - lo, lo + (1 << shift) - v)
        if best is None or d < best[0]:
            best = (d, k)
    d, k = best
    r = float(log(mpf(d) / mpf(2) ** scale, 2))
    print("closest to a multiple of pi/2: k = %d, |r| = 2^%.2f" % (k, r))


R = pi / 4 + mpf(2) ** -30
M = 400
GRID = [R * mp.sin(pi / 2 * (i + 1) / M) for i in range(M)]


def s_true(z):  # (sqrt z - sin sqrt z) / z^(3/2), as its series
    return sum((-1) ** (n + 1) * z ** (n - 1) / factorial(2 * n + 1) for n in range(1, 30))


def c_true(z):  # (cos sqrt z - 1 + z/2) / z^2
    return sum((-1) ** n * z ** (n - 2) / factorial(2 * n) for n in range(2, 30))


def points(kernel):
    out = []
    for r in GRID:
        z = r * r
        if kernel == "sin":
            out.append((z, s_true(z), r * z / sin(r)))
        else:
            out.append((z, c_true(z), z * z / cos(r)))
    return out


def lawson(pts, fixed, n, iters):
    """Minimax (by Lawson's reweighted least squares) of max |w (p - f)| over the grid, with
    the coefficients of degree < len(fixed) fixed."""
    free = list(range(len(fixed), n))
    u = [mpf(1) / len(pts)] * len(pts)
    best = None
    for _ in range(iters):
        a = matrix(len(free), len(free))
        b = matrix(len(free), 1)
        for (z, f, w), ui in zip(pts, u):
            t = f - sum(mpf(c) * z**k for k, c in enumerate(fixed))
            row = [w * z**k for k in free]
            for i in range(len(free)):
                b[i] += ui * row[i] * w * t
                for j in range(len(free)):
                    a[i, j] += ui * row[i] * row[j]
        x = lu_solve(a, b)
        errs = []
        for z, f, w in pts:
            p = sum(mpf(c) * z**k for k, c in enumerate(fixed))
            p += sum(x[i] * z**k for i, k in enumerate(free))
            errs.append(fabs(w * (p - f)))
        m = max(errs)
        if best is None or m < best[0]:
            best = (m, [x[i] for i in range(len(free))])
        total = sum(ui * e for ui, e in zip(u, errs))
        u = [ui * e / total for ui, e in zip(u, errs)]
    return best


def fit(kernel, n=6):
    pts = points(kernel)
    fixed = []
    while len(fixed) < n:
        _, x = lawson(pts, fixed, n, iters=150 if len(fixed) < n - 1 else 60)
        fixed.append(float(x[0]))
    err = max(fabs(w * (sum(mpf(c) * z**k for k, c in enumerate(fixed)) - f)) for z, f, w in pts)
    name = "S" if kernel == "sin" else "C"
    print(f"const {name}: [f64; {n}] = [  // relative error 2^{float(log(err, 2)):.2f}")
    for c in fixed:
        print(f"    {c!r}, // {c.hex()}")
    print("];")


if __name__ == "__main__":
    pieces()
    closest_multiple()
    fit("sin")
    fit("cos")
