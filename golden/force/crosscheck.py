"""Cross-check `softdisk eval` on any state file against an independent
implementation in exact arithmetic.

    python3 golden/force/crosscheck.py FILE.xyz --bin build/softdisk
        [--potential harmonic|hertzian] [--offset DELTA]

It parses the extended XYZ file itself, finds the overlapping pairs by a
float prefilter (all pairs within d_ij + 1e-6), then evaluates every
candidate pair exactly (fractions.Fraction, with the 60-digit square roots
of oracle.py) under the Lees-Edwards minimum image of docs/physics.md §4. It
runs `softdisk eval FILE --forces` and compares:
  energy                      1e-14 relative
  pxx, pyy, pxy, pressure,    1e-14 of max(|pxx|, |pyy|, |pxy|)
  shear_stress
  forces                      1e-14 of the largest pair force, plus per
                              contact of the disk the fixed-point quantum
                              2^-53 (softdisk rounds each pair force once)
                              and the double-precision floor 1.5 eps L/d_min^2:
                              a separation taken across the box is rounded to
                              eps L (eps = 2^-52), and |df/dr| <= 1.5/d^2
  contacts                    exactly, unless a pair lies within 1e-12 of
                              contact (reported)
Exit status 0 when everything agrees, 1 otherwise. Standard library only;
shares no code with softdisk.
"""
import argparse
import os
import shlex
import subprocess
import sys
import tempfile
from fractions import Fraction as Fr

sys.path.insert(0, os.path.dirname(os.path.abspath(__file__)))
from oracle import fsqrt  # noqa: E402  (60-digit square root as a Fraction)


def read_xyz(path):
    with open(path) as f:
        lines = f.read().splitlines()
    n = int(lines[0])
    head, keys = lines[1], {}
    i = 0
    while i < len(head):
        if head[i] == " ":
            i += 1
            continue
        eq = head.index("=", i)
        k = head[i:eq]
        if head[eq + 1] == '"':
            end = head.index('"', eq + 2)
            keys[k] = head[eq + 2:end]
            i = end + 1
        else:
            end = head.find(" ", eq)
            end = len(head) if end < 0 else end
            keys[k] = head[eq + 1:end]
            i = end
    lat = [float(v) for v in keys["Lattice"].split()]
    props = keys["Properties"].split(":")
    col, c = {}, 0
    for name, _typ, cnt in zip(props[0::3], props[1::3], props[2::3]):
        col[name] = c
        c += int(cnt)
    pos, rad = [], []
    for line in lines[2:2 + n]:
        t = line.split()
        pos.append((float(t[col["pos"]]), float(t[col["pos"] + 1])))
        rad.append(float(t[col["radius"]]))
    return dict(L=lat[0], D=float(keys.get("offset", lat[3])),
                potential=keys.get("potential"), pos=pos, rad=rad)


def min_image(dx, dy, L, D):
    """docs/physics.md §4, on exact or float numbers alike."""
    if dy > L / 2:
        dy -= L
        dx -= D
    elif dy < -L / 2:
        dy += L
        dx += D
    while dx > L / 2:
        dx -= L
    while dx < -L / 2:
        dx += L
    return dx, dy


def exact(cfg):
    L, D, pot = Fr(cfg["L"]), Fr(cfg["D"]), cfg["potential"]
    Lf, Df = cfg["L"], cfg["D"]
    pos, rad = cfg["pos"], cfg["rad"]
    n = len(pos)
    # Float prefilter on a cell grid (cells at least d_max + 1e-6 wide).
    dmax = 2 * max(rad) + 1e-6
    m = max(1, int(Lf // dmax))
    grid = {}
    for i, (x, y) in enumerate(pos):
        grid.setdefault((int(x / Lf * m) % m, int(y / Lf * m) % m), []).append(i)
    cand = set()
    shift = int(Df / Lf * m) + 1
    for (cx, cy), members in grid.items():
        for ddy in (-1, 0, 1):
            ry = (cy + ddy) % m
            span = range(-1 - shift, 2 + shift) if (cy + ddy) % m != cy + ddy else range(-1, 2)
            for ddx in span:
                for j in grid.get(((cx + ddx) % m, ry), ()):
                    for i in members:
                        if i < j:
                            cand.add((i, j))
    F = [[Fr(0), Fr(0)] for _ in range(n)]
    nc = [0] * n
    U, P = Fr(0), [[Fr(0), Fr(0)], [Fr(0), Fr(0)]]
    contacts, near, fpair = 0, 0, Fr(0)
    for i, j in sorted(cand):
        fx, fy = min_image(pos[i][0] - pos[j][0], pos[i][1] - pos[j][1], Lf, Df)
        d = rad[i] + rad[j]
        if fx * fx + fy * fy > (d + 1e-6) ** 2:
            continue
        rx, ry = min_image(Fr(pos[i][0]) - Fr(pos[j][0]),
                           Fr(pos[i][1]) - Fr(pos[j][1]), L, D)
        r2, dd = rx * rx + ry * ry, Fr(rad[i]) + Fr(rad[j])
        if abs(r2 - dd * dd) < Fr(1, 10**12) * dd * dd:
            near += 1
        if r2 >= dd * dd:
            continue
        r = fsqrt(r2)
        x = 1 - r / dd
        if pot == "harmonic":
            u, fm = x * x / 2, x / dd
        else:
            sx = fsqrt(x)
            u, fm = Fr(2, 5) * x * x * sx, x * sx / dd
        f = (fm * rx / r, fm * ry / r)
        fpair = max(fpair, fm)
        contacts += 1
        nc[i] += 1
        nc[j] += 1
        U += u
        for a in range(2):
            F[i][a] += f[a]
            F[j][a] -= f[a]
            for b in range(2):
                P[a][b] += (rx, ry)[a] * f[b]
    P = [[p / (L * L) for p in row] for row in P]
    return dict(energy=U, pxx=P[0][0], pyy=P[1][1], pxy=P[0][1],
                pressure=(P[0][0] + P[1][1]) / 2, shear_stress=-P[0][1],
                contacts=contacts, forces=F, nc=nc, fpair=fpair, near=near)


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("file")
    ap.add_argument("--bin", default="build/softdisk")
    ap.add_argument("--potential")
    ap.add_argument("--offset", type=float)
    a = ap.parse_args()
    cfg = read_xyz(a.file)
    if a.potential:
        cfg["potential"] = a.potential
    if a.offset is not None:
        cfg["D"] = a.offset
    ref = exact(cfg)
    with tempfile.TemporaryDirectory() as tmp:
        csv = os.path.join(tmp, "f.csv")
        cmd = [a.bin, "eval", a.file, "--forces", csv]
        if a.potential:
            cmd += ["--as-potential", a.potential]
        if a.offset is not None:
            cmd += ["--offset", repr(a.offset)]
        out = subprocess.run(cmd, check=True, capture_output=True, text=True).stdout
        got = dict(line.split() for line in out.splitlines())
        forces = [tuple(map(float, line.split(",")[1:])) for line in
                  open(csv).read().splitlines()[2:]]
    bad = []
    e = float(ref["energy"])
    if abs(float(got["energy"]) - e) > 1e-14 * abs(e):
        bad.append("energy %s vs %.17g" % (got["energy"], e))
    ps = max(abs(float(ref[k])) for k in ("pxx", "pyy", "pxy"))
    worst_p = 0.0
    for k in ("pxx", "pyy", "pxy", "pressure", "shear_stress"):
        dev = abs(float(got[k]) - float(ref[k]))
        worst_p = max(worst_p, dev / ps)
        if dev > 1e-14 * ps:
            bad.append("%s %s vs %.17g" % (k, got[k], float(ref[k])))
    if int(got["contacts"]) != ref["contacts"] and ref["near"] == 0:
        bad.append("contacts %s vs %d" % (got["contacts"], ref["contacts"]))
    fp = float(ref["fpair"])
    worst_f = 0.0
    floor = 2.0 ** -53 + 1.5 * 2.0 ** -52 * cfg["L"] / (2 * min(cfg["rad"])) ** 2
    for i, (fx, fy) in enumerate(forces):
        tol = 1e-14 * fp + ref["nc"][i] * floor
        for got_c, want in ((fx, ref["forces"][i][0]), (fy, ref["forces"][i][1])):
            dev = abs(got_c - float(want))
            worst_f = max(worst_f, dev)
            if dev > tol:
                bad.append("force %d: %.17g vs %.17g" % (i, got_c, float(want)))
    print("crosscheck %s: N %d, %d contacts (%d within 1e-12 of contact), "
          "largest stress deviation %.2e of scale, largest force deviation "
          "%.2e (pair-force scale %.3e, rounding floor %.2e per contact)"
          % (os.path.basename(a.file), len(forces), ref["contacts"], ref["near"],
             worst_p, worst_f, fp, floor))
    for b in bad[:20]:
        print("  MISMATCH", b)
    print("crosscheck: " + ("agree" if not bad else "%d mismatches" % len(bad))
          + " (" + " ".join(shlex.quote(c) for c in cmd) + ")")
    return 1 if bad else 0


if __name__ == "__main__":
    sys.exit(main())
