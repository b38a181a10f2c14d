"""Golden-value oracle for softdisk pair forces, energy and contact stress.

What it computes (docs/physics.md §1, §2, §4, §5; code units, eps = 1):
  overlap     x_ij = 1 - |r_ij| / d_ij,  d_ij = a_i + a_j,  contact iff x_ij > 0
  energy      U = sum_{i<j} (1/alpha) x_ij^alpha,  alpha = 2 (harmonic) or 5/2 (hertzian)
  force       f_ij = (1/d_ij) x_ij^(alpha-1) r_ij/|r_ij|,  f_ji = -f_ij,  F_i = sum_j f_ij
  stress      P_ab = (1/L^2) sum_{i<j} r_ij,a f_ij,b ; pressure (Pxx+Pyy)/2 ; shear -Pxy
with r_ij = r_i - r_j under the (Lees-Edwards) minimum image of docs/physics.md §4.

Independence: written from the equations only; it reads no C source and shares
no code with softdisk. It generates its own configurations (fixed seeds and
hand-placed clusters), writes them as extended-XYZ files, and writes the golden
values next to them.

Precision: every input number is the exact double written to the .xyz file
(repr round-trips), turned into a fractions.Fraction. All arithmetic is exact
rational arithmetic except square roots (|r_ij| and, for Hertz, sqrt(x_ij)),
which are decimal square roots correctly rounded to 60 significant digits and
then used as exact rationals. Outputs are therefore correct to ~1e-55 relative
and are printed with 20 significant digits.

Run:  cd /work/main && python3 golden/force/oracle.py
It rewrites golden/force/<case>.xyz and golden/force/<case>.txt, deterministically.
"""
import math
import os
import random
from decimal import Decimal, localcontext
from fractions import Fraction as Fr

HERE = os.path.dirname(os.path.abspath(__file__))
TOL = Fr(1, 10**6)           # keep-away distance from every discontinuity


def fsqrt(q):
    """sqrt of a non-negative Fraction, correctly rounded to 60 digits, as a Fraction."""
    with localcontext() as ctx:
        ctx.prec = 60
        return Fr(Decimal(q.numerator * q.denominator).sqrt()) / q.denominator


def min_image(pi, pj, L, D):
    """r_i - r_j (exact Fractions) under the Lees-Edwards minimum image, offset D.
    Also returns which images were taken: (crossed y boundary, wrapped x)."""
    dx, dy = pi[0] - pj[0], pi[1] - pj[1]
    ycross = abs(dy) > L / 2
    assert abs(abs(dy) - L / 2) > TOL, "|dy| too close to L/2"
    if dy > L / 2:
        dy -= L
        dx -= D
    elif dy < -L / 2:
        dy += L
        dx += D
    dx0 = dx
    while dx > L / 2:
        dx -= L
    while dx < -L / 2:
        dx += L
    assert abs(abs(dx) - L / 2) > TOL, "|dx| too close to L/2"
    return dx, dy, ycross, dx != dx0


def pair(pi, pj, ai, aj, L, D, potential):
    """(x, energy, f_ij, r_ij, image flags) for one pair; None when not in contact."""
    rx, ry, yc, xw = min_image(pi, pj, L, D)
    r2 = rx * rx + ry * ry
    assert r2 > 0, "coincident centres"
    d = ai + aj
    assert abs(r2 - d * d) > TOL * d, "pair distance within 1e-6 of contact"
    if r2 >= d * d:
        return None
    r = fsqrt(r2)
    x = 1 - r / d
    if potential == "harmonic":      # U = x^2/2,        |f| = x / d
        u, fmag = x * x / 2, x / d
    else:                            # U = (2/5) x^5/2,  |f| = x sqrt(x) / d
        sx = fsqrt(x)
        u, fmag = Fr(2, 5) * x * x * sx, x * sx / d
    return x, u, (fmag * rx / r, fmag * ry / r), (rx, ry), (yc, xw)


def compute(case):
    """Exact totals for one case, with self-checks."""
    L, D, pot = case["L"], case["D"], case["potential"]
    pos, rad = case["pos"], case["rad"]
    n = len(pos)
    F = [[Fr(0), Fr(0)] for _ in range(n)]
    U, P, contacts = Fr(0), [[Fr(0)] * 2 for _ in range(2)], 0
    cover = dict(y=0, x=0, xy=0)       # contacts through the y / x / both images
    for i in range(n):
        for j in range(i + 1, n):
            c = pair(pos[i], pos[j], rad[i], rad[j], L, D, pot)
            if c is None:
                continue
            x, u, f, rv, (yc, xw) = c
            cover["y"] += yc
            cover["x"] += xw
            cover["xy"] += yc and xw
            back = pair(pos[j], pos[i], rad[j], rad[i], L, D, pot)
            assert back[2] == (-f[0], -f[1]), "f_ji != -f_ij"
            contacts += 1
            U += u
            for k in range(2):
                F[i][k] += f[k]
                F[j][k] -= f[k]
                for m in range(2):
                    P[k][m] += rv[k] * f[m]
    assert sum(f[0] for f in F) == 0 and sum(f[1] for f in F) == 0, "sum F != 0"
    P = [[p / (L * L) for p in row] for row in P]
    return dict(energy=U, pxx=P[0][0], pyy=P[1][1], pxy=P[0][1],
                pressure=(P[0][0] + P[1][1]) / 2, shear_stress=-P[0][1],
                contacts=contacts, forces=F, Pyx=P[1][0], cover=cover)


def fmt(q):
    """Fraction -> 20 significant digits, C-style exponent (e-03)."""
    if q == 0:
        return "0.0000000000000000000e+00"
    with localcontext() as ctx:
        ctx.prec = 50
        s = format(Decimal(q.numerator) / Decimal(q.denominator), ".19e")
    mant, ex = s.split("e")
    return "%se%+03d" % (mant, int(ex))


# ---------------------------------------------------------------- configurations

def wrap(x, y, L, D):
    """Put an unwrapped float position into the box, Lees-Edwards style."""
    while y >= L:
        y -= L
        x -= D
    while y < 0:
        y += L
        x += D
    return x % L, y


def build(name, potential, L, D, clusters, radii, seed):
    """Grow clusters of overlapping disks (unwrapped around the given centres),
    rejecting any trial that brings a pair close to a discontinuity.
    Returns None if a disk cannot be placed in 2000 trials."""
    rng = random.Random(seed)
    case = dict(name=name, potential=potential, L=Fr(L), D=Fr(D), Lf=L, Df=D,
                pos=[], rad=[], xy=[], af=[])
    for (cx, cy), m in clusters:
        unwrapped, trials = [], 0
        while len(unwrapped) < m:
            trials += 1
            if trials > 2000:
                return None
            a = rng.choice(radii)
            if not unwrapped:
                ux, uy = cx + rng.uniform(-0.6, 0.6), cy + rng.uniform(-0.6, 0.6)
            else:
                px, py, pa = rng.choice(unwrapped)
                dist = (a + pa) * (1 - rng.uniform(0.03, 0.18))
                t = rng.uniform(0, 6.283185307179586)
                ux, uy = px + dist * math.cos(t), py + dist * math.sin(t)
            wx, wy = wrap(ux, uy, L, D)
            if not (0 <= wx < L and 0 <= wy < L):
                continue
            p, fa = (Fr(wx), Fr(wy)), Fr(a)
            try:
                ok = True
                for q, b in zip(case["pos"], case["rad"]):
                    c = pair(p, q, fa, b, case["L"], case["D"], potential)
                    rx, ry = min_image(p, q, case["L"], case["D"])[:2]
                    gap = (rx * rx + ry * ry) / (fa + b) ** 2
                    if c is None:
                        ok &= gap > Fr(101, 100)          # clearly apart
                    else:
                        ok &= Fr(1, 100) < c[0] < Fr(22, 100)
            except AssertionError:
                ok = False
            if ok:
                unwrapped.append((ux, uy, a))
                case["pos"].append(p)
                case["rad"].append(fa)
                case["xy"].append((wx, wy))
                case["af"].append(a)
    return case


def check(case):
    L, pos, rad = case["L"], case["pos"], case["rad"]
    assert L >= 2 * (2 * max(rad)), "box smaller than twice the largest contact distance"
    assert 0 <= case["D"] < L
    for p in pos:
        assert 0 <= p[0] < L and 0 <= p[1] < L
    for i in range(len(pos)):
        for j in range(i + 1, len(pos)):
            assert pos[i] != pos[j]
            pair(pos[i], pos[j], rad[i], rad[j], L, case["D"], case["potential"])


def species(a):
    # Element symbols, as ASE requires: Sm small, La large, X other radii.
    return {1.0: "Sm", 1.4: "La"}.get(a, "X")


def write(case, res):
    name, L, D = case["name"], case["Lf"], case["Df"]
    le = D != 0
    head = ('Lattice="%r 0 0 %r %r 0 0 0 1" Properties=species:S:1:pos:R:3:radius:R:1 '
            'pbc="T T F" softdisk_version=1 potential=%s boundary=%s strain=%s '
            'offset=%r step=0 time=0' % (L, D, L, case["potential"],
                                         "lees-edwards" if le else "periodic",
                                         repr(D / L) if le else "0", D))
    with open(os.path.join(HERE, name + ".xyz"), "w") as f:
        f.write("%d\n%s\n" % (len(case["xy"]), head))
        for (x, y), a in zip(case["xy"], case["af"]):
            f.write("%s %r %r 0 %r\n" % (species(a), x, y, a))
    with open(os.path.join(HERE, name + ".txt"), "w") as f:
        f.write("# softdisk golden oracle: exact rational arithmetic with 60-digit "
                "square roots (Python fractions/decimal)\n"
                "# command: python3 golden/force/oracle.py\n"
                "# input: golden/force/%s.xyz\n# potential: %s\n"
                "# tolerance: rtol 1e-14 per column, relative to the largest "
                "magnitude in that column\n" % (name, case["potential"]))
        for k in ("energy", "pxx", "pyy", "pxy", "pressure", "shear_stress"):
            f.write("%s %s\n" % (k, fmt(res[k])))
        f.write("contacts %d\n" % res["contacts"])
        for i, (fx, fy) in enumerate(res["forces"]):
            f.write("force %d %s %s\n" % (i, fmt(fx), fmt(fy)))


def corners(case, reach=1.6):
    """True if some disk sits within `reach` of each of the four box corners."""
    L = case["Lf"]
    return all(any(abs(x - cx) < reach and abs(y - cy) < reach for x, y in case["xy"])
               for cx in (0, L) for cy in (0, L))


MIX = [1.0, 1.4]
L3, L4 = 11.83619405726183, 11.40275913608452
# name, potential, L, D, clusters (unwrapped centre, size), radii, seed, requirement
CASES = [
    ("harmonic_periodic", "harmonic", 12.18374620193741, 0.0,
     [((3.91827461, 11.97364519), 6), ((8.81736401, 5.1630928), 4)], MIX, 102,
     lambda c, v: v["y"] >= 2),
    ("hertzian_le", "hertzian", 12.52917364018253, 3.712984036127519,
     [((5.29384716, 0.0), 7), ((9.3817264, 6.2039174), 5)], MIX, 289,
     lambda c, v: v["y"] >= 4),
    ("harmonic_corner_le", "harmonic", L3, 0.3701937 * L3,
     [((0.0, 0.0), 6), ((0.0, L3), 5)], MIX, 1680,
     lambda c, v: corners(c) and v["xy"] >= 2 and v["x"] - v["xy"] >= 2),
    ("hertzian_corner", "hertzian", L4, 0.0,
     [((0.93, 0.87), 2), ((L4 - 0.91, 0.89), 2), ((0.88, L4 - 0.92), 2),
      ((L4 - 0.86, L4 - 0.9), 2), ((5.7291836, 6.0183746), 2)], MIX, 519,
     lambda c, v: corners(c) and v["xy"] >= 2),
    ("harmonic_anyradii", "harmonic", 11.07361928471036, 0.0,
     [((2.61839471, 7.9182736), 5), ((8.0192837, 2.7361928), 3)],
     [0.7, 1.15, 1.9, 0.85, 1.3, 0.95, 1.6, 1.05], 507,
     lambda c, v: v["x"] >= 1),
]


def cases():
    """Each case: the first seed (counting up from its base) whose configuration
    meets the case's boundary-coverage requirement, has >= 4 contacts, and has
    |Pxy| >= max(Pxx, Pyy)/10 (so a double-precision sum for Pxy does not cancel;
    the other scalars are sums of non-negative terms)."""
    for name, pot, L, D, clusters, radii, seed, need in CASES:
        while True:
            case = build(name, pot, L, D, clusters, radii, seed)
            res = case and compute(case)
            if case and res["contacts"] >= 4 and need(case, res["cover"]) \
                    and 10 * abs(res["pxy"]) >= max(res["pxx"], res["pyy"]):
                yield case, res, seed
                break
            seed += 1


def main():
    for case, res, seed in cases():
        check(case)
        assert res["contacts"] >= 4
        assert res["pxy"] == res["Pyx"], "contact stress not symmetric"
        write(case, res)
        fmax = max(max(abs(fx), abs(fy)) for fx, fy in res["forces"])
        print("%-19s seed=%d N=%2d L=%r D=%r %s contacts=%d %s max|F|=%.3e" % (
            case["name"], seed, len(case["pos"]), case["Lf"], case["Df"],
            case["potential"], res["contacts"], res["cover"], float(fmax)))


if __name__ == "__main__":
    main()
