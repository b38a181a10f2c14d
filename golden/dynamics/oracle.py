#!/usr/bin/env python3
"""Dynamics oracle for softdisk: a few Euler or Heun steps in 60-digit decimal.

What it computes (docs/physics.md §2-§5; code units, eps = D = 1):
  forces      f_ij = (1/d_ij) x^(alpha-1) r_ij/|r_ij|, x = 1 - |r_ij|/d_ij > 0,
              alpha = 2 (harmonic) or 5/2 (hertzian), F_i = sum_j f_ij, r_ij the
              Lees-Edwards minimum image (§4.3)
  velocities  v_i = F_i + c_i:  ss       c_i = gdot y_i x-hat
                                srf-csf  c_i = f n_i
                                srf-cpv  c_i = f n_i with, at every evaluation,
                                f = (vpar - (1/N) sum F_i.n_i) / ((1/N) sum |n_i|^2)
  Euler       r^{n+1} = r^n + dt k1
  Heun        r* = r^n + dt k1 (not wrapped), k2 = v(r*, t^{n+1}),
              r^{n+1} = r^n + dt (k1 + k2)/2
  ss box      before stage 2 the strain grows by gdot dt and the offset by
              gdot dt L, reduced into [0, L); stage 2 and the final wrap use it;
              y_i in c_i is the y of the configuration (r* unwrapped at stage 2)
  wrap        only at the end of a step: through y = L, y -> y - L and
              x -> x - offset (through y = 0 the opposite), then x into [0, L)
  row n       the configuration r^n with F(r^n) and the stage-1 velocities k1:
              contact tensor P^c = (1/L^2) sum_{i<j} r_ij,a f_ij,b, velocity
              tensor P^v = (1/L^2) sum_i dv_a dv_b with dv_i = F_i (ss) or
              v_i - v_par n_i (srf), sigma = -(P^c_xy + P^v_xy),
              pressure = (P_xx + P_yy)/2 of the sum, v_par = (1/N) sum v_i.n_i,
              sigma_R = -(1/(2 L sqrt(N))) sum F_i.n_i
It is written from these equations alone and imports nothing of softdisk.

Arithmetic: decimal, 60 significant digits, round half even. fractions.Fraction
would be exact for + - * /, but the square roots (|r_ij| and, for Hertz, sqrt(x),
so x^1.5 = x sqrt(x)) must be rounded anyway, and rational positions fed back
through a dozen steps grow their denominators without bound; decimal keeps every
number at 60 digits and a case runs in about a second. The inputs enter
exactly: each number of the files is read as the double a C reader gets
(float() rounds correctly, as strtod does), and every double is a finite
decimal, converted by Decimal() without rounding. Each operation (+ - * /
sqrt) is then correctly rounded, relative error <= 5e-60. The one
cancellation is x = 1 - r/d, which keeps an absolute error of ~1e-59; the
oracle refuses any pair within 1e-9 of its contact distance
(|r^2/d^2 - 1| <= 1e-9), so a positive x exceeds 5e-10 and is known to
1e-49 relative: one force evaluation is good to ~1e-48 of the largest force.
Errors carried from step to step grow by at most the norm of the step's
Jacobian, below exp(dt |J|) < 5 here (|J| <= 2 x 6 x 1.5/d^2 < 4.5 eps/r0^2:
at most 5 contacts per disk, the header's "most contacts", 1.5/d^2 the
stiffness of one, the factor 2 CPV's f; dt <= 0.32), so after 20 steps every value
is known to better than 5^20 x 20 x 1e-48 < 1e-32 of its scale: sixteen
orders of magnitude below the resolution of a double. This is checked a
posteriori on every run: each case is computed again with 90 digits, and the
largest difference, relative to the scale of its quantity, is written in the
header of the output (about 1e-58) and must be below 1e-40.

A row is refused (an AssertionError) if a pair is within 1e-9 of its contact
distance, a final position or the offset within 1e-9 L of a box edge, or a
minimum image ambiguous, since there double-precision code could take the
other branch of a discontinuity; `make` then moves to the next seed.

Use:
  python3 golden/dynamics/oracle.py run CASE.ini [OUT.txt]
      CASE.ini names the state file (state = FILE.xyz, beside it), the scene,
      integrator, dt, steps and the scene's rate; writes the rows of steps
      0..steps to OUT.txt (default: standard output).
  python3 golden/dynamics/oracle.py make OUTDIR
      generates every case of CASES (state, parameters, rows) into OUTDIR,
      deterministically; `make golden-oracle` compares them with
      golden/dynamics/ byte for byte.
The format is described in golden/dynamics/README.md.
"""
import math
import os
import random
import re
import sys
from decimal import ROUND_FLOOR, ROUND_HALF_EVEN, Decimal, localcontext

PREC = 60                 # digits of the written rows
CHECK_PREC = 90           # digits of the a-posteriori check
CHECK_BOUND = Decimal("1e-40")
MARGIN = Decimal("1e-9")  # keep-away distance from every discontinuity
DIGITS = 20               # significant digits written


# ---------------------------------------------------------------- input files

def exact(text):
    """The double a C reader (strtod) gets from text, as an exact Decimal."""
    return Decimal(float(text))


def read_xyz(path):
    """A state file as softdisk writes it (docs/io.md)."""
    with open(path) as fp:
        lines = fp.read().splitlines()
    n = int(lines[0])
    kv = {m.group(1): (m.group(3) if m.group(3) is not None else m.group(2))
          for m in re.finditer(r'(\w+)=("([^"]*)"|\S+)', lines[1])}
    lat = kv["Lattice"].split()
    L, D = exact(lat[0]), exact(lat[3])
    assert exact(lat[4]) == L and all(float(lat[k]) == 0 for k in (1, 2, 5, 6, 7)), \
        "%s: not a square Lees-Edwards lattice" % path
    props = kv["Properties"].split(":")
    col, at = {}, 0
    for k in range(0, len(props), 3):
        col[props[k]] = at
        at += int(props[k + 2])
    st = dict(L=L, offset=exact(kv.get("offset", lat[3])),
              strain=exact(kv.get("strain", "0")),
              lees_edwards=kv.get("boundary", "periodic") == "lees-edwards",
              potential=kv["potential"], x=[], y=[], a=[], nx=None, ny=None)
    assert st["offset"] == D, "%s: offset= differs from the lattice" % path
    if "dir" in col:
        st["nx"], st["ny"] = [], []
    for line in lines[2:2 + n]:
        tok = line.split()
        assert len(tok) == at, "%s: a disk line has %d columns" % (path, len(tok))
        st["x"].append(exact(tok[col["pos"]]))
        st["y"].append(exact(tok[col["pos"] + 1]))
        st["a"].append(exact(tok[col["radius"]]))
        if "dir" in col:
            st["nx"].append(exact(tok[col["dir"]]))
            st["ny"].append(exact(tok[col["dir"] + 1]))
    assert len(st["x"]) == n, "%s: %d disk lines for N = %d" % (path, len(st["x"]), n)
    return st


def read_ini(path):
    """key = value lines, # comments."""
    par = {}
    with open(path) as fp:
        for line in fp:
            line = line.split("#", 1)[0].strip()
            if line:
                k, v = (t.strip() for t in line.split("=", 1))
                par[k] = v
    return par


# ---------------------------------------------------------------- the model

def min_image(dx, dy, L, D):
    """physics.md §4.3 on an exact separation (|dx|, |dy| < 2L on entry)."""
    half = L / 2
    assert abs(abs(dy) - half) > MARGIN * L, "|dy| within 1e-9 L of L/2"
    if dy > half:
        dy -= L
        dx -= D
    elif dy < -half:
        dy += L
        dx += D
    assert abs(dy) < half
    while dx > half:
        dx -= L
    while dx < -half:
        dx += L
    assert abs(abs(dx) - half) > MARGIN * L, "|dx| within 1e-9 L of L/2"
    return dx, dy


def forces(st, x, y, D):
    """F_i, energy, contact tensor (sum r_a f_b, not yet / L^2), contacts,
    and the set of contacting pairs, at positions x, y and offset D."""
    L, a, hertz = st["L"], st["a"], st["potential"] == "hertzian"
    n = len(x)
    fx, fy = [Decimal(0)] * n, [Decimal(0)] * n
    U = sxx = syy = sxy = Decimal(0)
    pairs = set()
    for i in range(n):
        for j in range(i + 1, n):
            dx, dy = min_image(x[i] - x[j], y[i] - y[j], L, D)
            r2 = dx * dx + dy * dy
            d = a[i] + a[j]
            d2 = d * d
            assert abs(r2 - d2) > MARGIN * d2, \
                "disks %d and %d within 1e-9 of contact" % (i, j)
            if r2 >= d2:
                continue
            r = r2.sqrt()
            xo = 1 - r / d
            if hertz:       # U = (2/5) x^2 sqrt(x), |f| = x sqrt(x) / d
                sx = xo.sqrt()
                u, fm = 2 * xo * xo * sx / 5, xo * sx / d
            else:           # U = x^2 / 2, |f| = x / d
                u, fm = xo * xo / 2, xo / d
            px, py = fm * dx / r, fm * dy / r
            fx[i] += px
            fy[i] += py
            fx[j] -= px
            fy[j] -= py
            U += u
            sxx += dx * px
            syy += dy * py
            sxy += dx * py
            pairs.add((i, j))
    return dict(fx=fx, fy=fy, U=U, sxx=sxx, syy=syy, sxy=sxy, pairs=pairs)


def velocities(st, par, F, y):
    """k_i = F_i + c_i and the self-force used (None for ss)."""
    n = len(y)
    if par["scene"] == "ss":
        g = par["gdot"]
        return [F["fx"][i] + g * y[i] for i in range(n)], list(F["fy"]), None
    nx, ny = st["nx"], st["ny"]
    if par["scene"] == "srf-csf":
        f = par["f"]
    else:
        fn = sum(F["fx"][i] * nx[i] + F["fy"][i] * ny[i] for i in range(n)) / n
        nn = sum(nx[i] * nx[i] + ny[i] * ny[i] for i in range(n)) / n
        f = (par["vpar"] - fn) / nn
    return ([F["fx"][i] + f * nx[i] for i in range(n)],
            [F["fy"][i] + f * ny[i] for i in range(n)], f)


def away_from_edge(v, L, what):
    """v is not within 1e-9 L of a multiple of L (a wrap boundary)."""
    k = (v / L).to_integral_value(rounding=ROUND_FLOOR)
    rem = v - k * L
    assert MARGIN * L < rem < L - MARGIN * L, "%s within 1e-9 L of a box edge" % what


def wrap(st, x, y, D, events):
    """physics.md §4.4: y into [0, L) shifting x by -k offset, then x."""
    L = st["L"]
    for i in range(len(x)):
        away_from_edge(y[i], L, "y of disk %d" % i)
        k = (y[i] / L).to_integral_value(rounding=ROUND_FLOOR)
        if k != 0:
            events["top" if k > 0 else "bottom"] += 1
            y[i] -= k * L
            x[i] -= k * D
        away_from_edge(x[i], L, "x of disk %d" % i)
        k = (x[i] / L).to_integral_value(rounding=ROUND_FLOOR)
        if k != 0:
            events["xwrap"] += 1
            x[i] -= k * L


def observe(st, par, F, kx, ky, f, step, strain, D):
    """The quantities of row `step` (configuration r^n, velocities k1)."""
    L, n = st["L"], len(kx)
    area = L * L
    row = dict(step=step, t=step * par["dt"], fx=F["fx"], fy=F["fy"],
               contacts=len(F["pairs"]), energy_per_disk=F["U"] / n,
               pxx_c=F["sxx"] / area, pyy_c=F["syy"] / area, pxy_c=F["sxy"] / area)
    if par["scene"] == "ss":
        row["strain"], row["offset"] = strain, D
        dvx, dvy = F["fx"], F["fy"]
    else:
        nx, ny = st["nx"], st["ny"]
        vpar = sum(kx[i] * nx[i] + ky[i] * ny[i] for i in range(n)) / n
        fn = sum(F["fx"][i] * nx[i] + F["fy"][i] * ny[i] for i in range(n))
        row["f"], row["vpar"] = f, vpar
        row["sigma_R"] = -fn / (2 * L * Decimal(n).sqrt())
        dvx = [kx[i] - vpar * nx[i] for i in range(n)]
        dvy = [ky[i] - vpar * ny[i] for i in range(n)]
    row["_dvsum"] = sum(max(abs(dvx[i]), abs(dvy[i])) for i in range(n))
    row["pxx_v"] = sum(v * v for v in dvx) / area
    row["pyy_v"] = sum(v * v for v in dvy) / area
    row["pxy_v"] = sum(dvx[i] * dvy[i] for i in range(n)) / area
    row["sigma"] = -(row["pxy_c"] + row["pxy_v"])
    row["pressure"] = ((row["pxx_c"] + row["pxx_v"]) + (row["pyy_c"] + row["pyy_v"])) / 2
    return row


def simulate(st, par, prec):
    """Rows 0..steps at `prec` digits, and what happened on the way."""
    with localcontext() as ctx:
        ctx.prec = prec
        ctx.rounding = ROUND_HALF_EVEN
        L, dt, heun = st["L"], par["dt"], par["integrator"] == "heun"
        ss = par["scene"] == "ss"
        assert ss == st["lees_edwards"], "ss needs a Lees-Edwards box, srf a periodic one"
        assert ss or st["nx"] is not None, "an srf scene needs directions"
        assert L / 2 > 2 * max(st["a"]), "box too small for one image per pair"
        x, y, D, strain = list(st["x"]), list(st["y"]), st["offset"], st["strain"]
        n = len(x)
        events = dict(top=0, bottom=0, xwrap=0, offset_wraps=0, stage2_outside=0,
                      contacts_changed=0, most_contacts=0)
        rows, before = [], None
        for step in range(par["steps"] + 1):
            F1 = forces(st, x, y, D)
            if before is not None and F1["pairs"] != before:
                events["contacts_changed"] += 1
            before = F1["pairs"]
            degree = [0] * n
            for i, j in F1["pairs"]:
                degree[i] += 1
                degree[j] += 1
            events["most_contacts"] = max(events["most_contacts"], max(degree))
            k1x, k1y, f1 = velocities(st, par, F1, y)
            row = observe(st, par, F1, k1x, k1y, f1, step, strain, D)
            row["x"], row["y"] = list(x), list(y)
            rows.append(row)
            if step == par["steps"]:
                break
            if ss:
                # The strain and offset of t^{n+1}, seen by stage 2 and the wrap.
                strain += par["gdot"] * dt
                D += par["gdot"] * dt * L
                if D >= L or D < 0:
                    events["offset_wraps"] += 1
                D -= (D / L).to_integral_value(rounding=ROUND_FLOOR) * L
                away_from_edge(D, L, "the offset")
            if heun:
                xs = [x[i] + dt * k1x[i] for i in range(n)]
                ys = [y[i] + dt * k1y[i] for i in range(n)]
                events["stage2_outside"] += sum(1 for v in ys if v < 0 or v >= L)
                F2 = forces(st, xs, ys, D)
                k2x, k2y, f2 = velocities(st, par, F2, ys)
                if f2 is not None and par["scene"] == "srf-cpv":
                    row["f_stage2"] = f2
                x = [x[i] + dt * (k1x[i] + k2x[i]) / 2 for i in range(n)]
                y = [y[i] + dt * (k1y[i] + k2y[i]) / 2 for i in range(n)]
            else:
                x = [x[i] + dt * k1x[i] for i in range(n)]
                y = [y[i] + dt * k1y[i] for i in range(n)]
            wrap(st, x, y, D, events)
        return rows, events


# ---------------------------------------------------------------- output

ROW_KEYS = ("t", "strain", "offset", "contacts", "energy_per_disk",
            "pxx_c", "pyy_c", "pxy_c", "pxx_v", "pyy_v", "pxy_v", "sigma",
            "pressure", "f", "f_stage2", "vpar", "sigma_R")


def fmt(v):
    """20 significant digits, C-style exponent (e-03), round half even."""
    if v == 0:
        return "0.0000000000000000000e+00"
    with localcontext() as ctx:
        ctx.prec = 80
        ctx.rounding = ROUND_HALF_EVEN
        mant, ex = format(v, ".%de" % (DIGITS - 1)).split("e")
    return "%se%+03d" % (mant, int(ex))


def scales(st, row):
    """The scale each quantity of a row is judged against, as in
    tests/test_golden.c (golden/dynamics/README.md)."""
    L = st["L"]
    fmax = max(max(abs(v) for v in row["fx"]), max(abs(v) for v in row["fy"]))
    fs = max(fmax, 1 / (2 * min(st["a"])))
    pc = max(abs(row[k]) for k in ("pxx_c", "pyy_c", "pxy_c"))
    pv = max(abs(row[k]) for k in ("pxx_v", "pyy_v", "pxy_v")) \
        + 2 * row["_dvsum"] * fs / (L * L)
    sc = dict(t=abs(row["t"]), strain=abs(row.get("strain", 0)), offset=L,
              contacts=1, energy_per_disk=abs(row["energy_per_disk"]),
              pos=L, force=fs)
    for k in ("pxx_c", "pyy_c", "pxy_c"):
        sc[k] = pc
    for k in ("pxx_v", "pyy_v", "pxy_v"):
        sc[k] = pv
    sc["sigma"] = sc["pressure"] = pc + pv
    drive = abs(row.get("f", 0)) + fs
    for k in ("f", "f_stage2", "vpar", "sigma_R"):
        sc[k] = drive + (abs(row[k]) if k in row else 0)
    return sc


def largest_difference(st, rows, check):
    """max over rows and quantities of |a - b| / scale of two runs."""
    worst = Decimal(0)
    with localcontext() as ctx:
        ctx.prec = CHECK_PREC
        for a, b in zip(rows, check):
            sc = scales(st, b)
            pairs = [(a[k], b[k], sc[k]) for k in ROW_KEYS if k in b]
            for i in range(len(b["x"])):
                pairs += [(a["x"][i], b["x"][i], sc["pos"]), (a["y"][i], b["y"][i], sc["pos"]),
                          (a["fx"][i], b["fx"][i], sc["force"]),
                          (a["fy"][i], b["fy"][i], sc["force"])]
            for u, v, s in pairs:
                if u != v:
                    worst = max(worst, abs(u - v) / s)
    return worst


def describe(name, st, par):
    rate = {"ss": "gdot", "srf-csf": "f", "srf-cpv": "vpar"}[par["scene"]]
    return ("%s: scene %s, integrator %s, potential %s, N = %d, L = %s, dt = %s, "
            "steps = %d, %s = %s" % (
                name, par["scene"], par["integrator"], st["potential"], len(st["x"]),
                repr(float(st["L"])), repr(float(par["dt"])), par["steps"], rate,
                repr(float(par[rate]))))


def write_rows(fp, name, st, par, rows, events, worst):
    fp.write("# softdisk dynamics oracle (golden/dynamics/oracle.py): the equations of "
             "docs/physics.md §3, decimal arithmetic with %d significant digits\n" % PREC)
    fp.write("# command: python3 golden/dynamics/oracle.py run golden/dynamics/%s.ini\n"
             % name)
    fp.write("# case: %s\n" % describe(name, st, par))
    fp.write("# precision check: a %d-digit run differs by at most %s of each "
             "quantity's scale\n" % (CHECK_PREC, "%.1e" % float(worst) if worst else "0"))
    fp.write("# events: offset wraps %d, exits through y = L %d, through y = 0 %d, "
             "x wraps %d, stage-2 positions outside 0 <= y < L %d, steps whose "
             "contact set changed %d, most contacts of a disk %d\n" % (
                 events["offset_wraps"], events["top"], events["bottom"],
                 events["xwrap"], events["stage2_outside"], events["contacts_changed"],
                 events["most_contacts"]))
    fp.write("# row n: r^n, F(r^n) and the stage-1 velocities; format and tolerances: "
             "golden/dynamics/README.md\n")
    for row in rows:
        fp.write("step %d\n" % row["step"])
        for k in ROW_KEYS:
            if k not in row:
                continue
            fp.write("%s %s\n" % (k, row[k] if k == "contacts" else fmt(row[k])))
        for i in range(len(row["x"])):
            fp.write("disk %d %s %s %s %s\n" % (i, fmt(row["x"][i]), fmt(row["y"][i]),
                                                 fmt(row["fx"][i]), fmt(row["fy"][i])))


def load_case(ini):
    """The state and parameters of a case file (exact Decimals)."""
    raw = read_ini(ini)
    st = read_xyz(os.path.join(os.path.dirname(os.path.abspath(ini)), raw["state"]))
    par = dict(scene=raw["scene"], integrator=raw["integrator"], steps=int(raw["steps"]),
               dt=exact(raw["dt"]))
    assert par["scene"] in ("ss", "srf-csf", "srf-cpv"), "unknown scene " + par["scene"]
    assert par["integrator"] in ("euler", "heun"), "unknown integrator"
    for k in ("gdot", "f", "vpar"):
        if k in raw:
            par[k] = exact(raw[k])
    return st, par


def finish(name, st, par, rows, events, out):
    """Check rows computed at PREC against a CHECK_PREC run and write them."""
    check, _ = simulate(st, par, CHECK_PREC)
    worst = largest_difference(st, rows, check)
    assert worst < CHECK_BOUND, "%s: the %d-digit run differs by %.1e" % (
        name, CHECK_PREC, float(worst))
    write_rows(out, name, st, par, rows, events, worst)
    return worst


def run_case(ini, out):
    """Simulate a case and write its rows to the stream `out`."""
    name = os.path.splitext(os.path.basename(ini))[0]
    st, par = load_case(ini)
    rows, events = simulate(st, par, PREC)
    return finish(name, st, par, rows, events, out)


# ---------------------------------------------------------------- the cases

def species(a):
    return {1.0: "Sm", 1.4: "La"}.get(a, "X")


def float_min_image(dx, dy, L, D):
    if dy > L / 2:
        dy, dx = dy - L, dx - D
    elif dy < -L / 2:
        dy, dx = dy + L, dx + D
    return dx - L * round(dx / L), dy


def generate(spec, seed):
    """A state of the 50:50 mixture (radii 1 and 1.4) by random sequential
    placement: every pair either overlaps by 0.02 < x < 0.25 or is more than
    2 % beyond contact. Only + - * / and sqrt on doubles and Python's
    Mersenne Twister, so the same bits on any machine. None if a disk cannot
    be placed in 20000 trials."""
    rng = random.Random(seed)
    N = spec["n"]
    L = math.sqrt(N * math.pi * (1 + 1.4 * 1.4) / (2 * spec["phi"]))
    ss = spec["scene"] == "ss"
    D = 0.0
    if ss:
        # The offset wraps in the middle of the run, up or down.
        travel = abs(spec["rate"]) * spec["dt"] * spec["steps"]
        D = L * (1 - 0.4617 * travel) if spec["rate"] > 0 else L * 0.4617 * travel
    a = [1.0] * (N // 2) + [1.4] * (N - N // 2)
    x, y = [], []

    def fits(i, xi, yi):
        if not (0 <= xi < L and 0 <= yi < L):
            return False
        for j in range(i):
            dx, dy = float_min_image(xi - x[j], yi - y[j], L, D)
            q = math.sqrt(dx * dx + dy * dy) / (a[i] + a[j])
            if not (0.75 < q < 0.98 or q > 1.02):
                return False
        return True

    # ss: two disks just below y = L, each with a neighbour under it that
    # pushes it up, and two just above y = 0 pushed down, so that disks leave
    # through both edges; the first disks of each size go there.
    anchors = []
    if ss:
        for k, (i, j) in enumerate(((0, N // 2), (1, N // 2 + 1),
                                    (2, N // 2 + 2), (3, N // 2 + 3))):
            up = k < 2
            anchors.append((i, j, up))
    placed = {}
    for i, j, up in anchors:
        for _ in range(2000):
            xi = L * rng.random()
            yi = L - 0.01 - 0.05 * rng.random() if up else 0.01 + 0.05 * rng.random()
            s = 0.6 * (2 * rng.random() - 1)
            q = (0.8 + 0.1 * rng.random()) * (a[i] + a[j]) / math.sqrt(1 + s * s)
            xj, yj = xi + q * s, yi - q if up else yi + q
            placed[i], placed[j] = (xi, yi), (xj % L, yj)
            break
    for i in range(N):
        for _ in range(20000):
            if i in placed:
                xi, yi = placed.pop(i)
            else:
                xi, yi = L * rng.random(), L * rng.random()
            if fits(i, xi, yi):
                x.append(xi)
                y.append(yi)
                break
        else:
            return None
    st = dict(L=L, offset=D, strain=(3 + D / L) if ss else 0.0, le=ss, x=x, y=y, a=a,
              potential=spec["potential"], nx=None, ny=None)
    if not ss:
        # Marsaglia's directions for half the disks, their opposites for the
        # other half (a shuffled pairing): sum n_i = 0 exactly.
        half = []
        while len(half) < N // 2:
            u, v = 2 * rng.random() - 1, 2 * rng.random() - 1
            q = u * u + v * v
            if 0 < q < 1:
                s = math.sqrt(q)
                half.append((u / s, v / s))
        order = list(range(N))
        rng.shuffle(order)
        st["nx"], st["ny"] = [0.0] * N, [0.0] * N
        for k, (u, v) in enumerate(half):
            st["nx"][order[2 * k]], st["ny"][order[2 * k]] = u, v
            st["nx"][order[2 * k + 1]], st["ny"][order[2 * k + 1]] = -u, -v
    return st


def write_state(path, st):
    """The state file exactly as softdisk's writer formats it (docs/io.md)."""
    L, D, dirs = st["L"], st["offset"], st["nx"] is not None
    with open(path, "w") as fp:
        fp.write("%d\n" % len(st["x"]))
        fp.write('Lattice="%.17g 0 0 %.17g %.17g 0 0 0 1" '
                 'Properties=species:S:1:pos:R:3:radius:R:1%s pbc="T T F" '
                 'softdisk_version=1 potential=%s boundary=%s strain=%.17g '
                 'offset=%.17g step=0 time=0\n' % (
                     L, D, L, ":dir:R:2" if dirs else "", st["potential"],
                     "lees-edwards" if st["le"] else "periodic", st["strain"], D))
        for i in range(len(st["x"])):
            fp.write("%s %.17g %.17g 0 %.17g" % (species(st["a"][i]), st["x"][i],
                                                 st["y"][i], st["a"][i]))
            if dirs:
                fp.write(" %.17g %.17g" % (st["nx"][i], st["ny"][i]))
            fp.write("\n")


def write_ini(path, name, spec):
    rate = {"ss": "gdot", "srf-csf": "f", "srf-cpv": "vpar"}[spec["scene"]]
    with open(path, "w") as fp:
        fp.write("# softdisk dynamics oracle case %s (golden/dynamics/README.md)\n"
                 "state = %s.xyz\nscene = %s\nintegrator = %s\ndt = %r\n"
                 "steps = %d\n%s = %r\n" % (
                     name, name, spec["scene"], spec["integrator"], spec["dt"],
                     spec["steps"], rate, spec["rate"]))


def accepted(spec, rows, events):
    """What a case must exercise besides the step itself."""
    n = spec["n"]
    ok = rows[0]["contacts"] >= n // 2 and events["contacts_changed"] >= 1
    if spec["scene"] == "ss":
        ok = ok and events["offset_wraps"] >= 1 and events["top"] >= 1 \
            and events["bottom"] >= 1
        if spec["integrator"] == "heun":
            ok = ok and events["stage2_outside"] >= 1
    else:
        ok = ok and events["top"] + events["bottom"] >= 1
    return ok


# name, scene, integrator, potential, N, phi, dt, steps, rate, first seed
CASES = [
    ("ss_harmonic_euler", "ss", "euler", "harmonic", 32, 0.8471, 0.2137, 16,
     -0.0913, 3),
    ("ss_hertzian_heun", "ss", "heun", "hertzian", 24, 0.8629, 0.2671, 12,
     0.1187, 19),
    ("csf_harmonic_heun", "srf-csf", "heun", "harmonic", 16, 0.8517, 0.1931, 12,
     0.0737, 1),
    ("csf_hertzian_euler", "srf-csf", "euler", "hertzian", 8, 0.8413, 0.3119, 20,
     0.0419, 1),
    ("cpv_hertzian_heun", "srf-cpv", "heun", "hertzian", 64, 0.8581, 0.2459, 10,
     0.0273, 2),
    ("cpv_harmonic_euler", "srf-cpv", "euler", "harmonic", 48, 0.8537, 0.1873, 16,
     0.0219, 2),
]


def make(outdir):
    os.makedirs(outdir, exist_ok=True)
    for name, scene, integ, pot, n, phi, dt, steps, rate, seed in CASES:
        spec = dict(scene=scene, integrator=integ, potential=pot, n=n, phi=phi,
                    dt=dt, steps=steps, rate=rate)
        ini = os.path.join(outdir, name + ".ini")
        while True:
            gen = generate(spec, seed)
            if gen is not None:
                write_state(os.path.join(outdir, name + ".xyz"), gen)
                write_ini(ini, name, spec)
                st, par = load_case(ini)
                try:
                    rows, events = simulate(st, par, PREC)
                    if accepted(spec, rows, events):
                        break
                except AssertionError as e:
                    print("%s seed %d: %s" % (name, seed, e), flush=True)
            seed += 1
        with open(os.path.join(outdir, name + ".txt"), "w") as fp:
            worst = finish(name, st, par, rows, events, fp)
        print("%-19s seed=%d N=%2d steps=%2d contacts=%d..%d %s check=%.1e" % (
            name, seed, n, steps, min(r["contacts"] for r in rows),
            max(r["contacts"] for r in rows), events, float(worst)))


def main(argv):
    if len(argv) == 3 and argv[1] == "make":
        make(argv[2])
    elif len(argv) in (3, 4) and argv[1] == "run":
        if len(argv) == 4:
            with open(argv[3], "w") as fp:
                run_case(argv[2], fp)
        else:
            run_case(argv[2], sys.stdout)
    else:
        sys.stderr.write("usage: oracle.py run CASE.ini [OUT.txt] | make OUTDIR\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
