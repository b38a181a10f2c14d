"""Read a softdisk state file with ASE (Debian's python3-ase) and check that
ASE sees what softdisk wrote: N, the Lees-Edwards lattice (L, 0, 0),
(offset, L, 0), periodicity, positions, radii and the header keys; and that
ASE's own minimum-image distances on that lattice equal the Lees-Edwards
minimum image of docs/physics.md §4 for every pair closer than L/2 (where the
minimum image is unique, so both must find it), contacts included.

It fails if it compared nothing: no disks, no pairs, no contacts, or, when
the offset is not zero, no pair whose image crosses the sheared boundary.
It prints what it compared.

    /usr/bin/python3 tests/ase_read.py FILE.xyz
"""
import math
import sys

from ase.geometry import get_distances
from ase.io import read


def le_image(xi, yi, xj, yj, L, D):
    """The Lees-Edwards minimum image of r_i - r_j (docs/physics.md §4) and
    whether it crossed the boundary at y = 0 or L."""
    dx, dy = xi - xj, yi - yj
    crossed = abs(dy) > L / 2
    if dy > L / 2:
        dy -= L
        dx -= D
    elif dy < -L / 2:
        dy += L
        dx += D
    dx -= L * round(dx / L)
    return dx, dy, crossed


def main(path):
    atoms = read(path, format="extxyz")
    with open(path) as f:
        lines = f.read().splitlines()
    n = int(lines[0])
    head = lines[1]
    L = float(head.split('Lattice="')[1].split()[0])
    D = float(head.split("offset=")[1].split()[0])
    rows = [line.split() for line in lines[2:2 + n]]
    assert n > 0 and len(rows) == n, (path, n, len(rows))
    xy = [[float(r[1]), float(r[2])] for r in rows]
    rad = [float(r[4]) for r in rows]
    assert len(atoms) == n, (len(atoms), n)
    cell = atoms.cell[:].tolist()
    assert cell == [[L, 0, 0], [D, L, 0], [0, 0, 1]], cell
    assert list(atoms.pbc) == [True, True, False], atoms.pbc
    pos = atoms.positions.tolist()
    assert [p[:2] for p in pos] == xy
    assert atoms.arrays["radius"].tolist() == rad
    assert atoms.info["potential"] in ("harmonic", "hertzian"), atoms.info
    assert float(atoms.info["offset"]) == D
    # Pairs closer than L/2 by the Lees-Edwards (docs/physics.md §4) minimum image.
    pairs = contacts = crossed = 0
    for i in range(n):
        js, rs = [], []
        for j in range(i + 1, n):
            dx, dy, c = le_image(xy[i][0], xy[i][1], xy[j][0], xy[j][1], L, D)
            r = math.hypot(dx, dy)
            if r < L / 2:
                js.append(j)
                rs.append(r)
                contacts += r < rad[i] + rad[j]
                crossed += c
        if not js:
            continue
        _, d_ase = get_distances(atoms.positions[i:i + 1], atoms.positions[js],
                                 cell=atoms.cell, pbc=atoms.pbc)
        d_ase = d_ase.tolist()[0]
        for j, r, d in zip(js, rs, d_ase):
            assert abs(d - r) <= 1e-12, (path, i, j, d, r)
        pairs += len(js)
    assert pairs > 0, "%s: no pair closer than L/2 was compared" % path
    assert contacts > 0, "%s: no contact was compared" % path
    assert D == 0.0 or crossed > 0, \
        "%s: offset %r, but no compared pair crossed the sheared boundary" \
        % (path, D)
    print("ase_read: ASE %s reads %s: N = %d disks, cell, pbc, positions, "
          "radii and keys exact; %d pair distances below L/2 (%d contacts, "
          "%d across the y boundary, offset %.6g) equal the Lees-Edwards "
          "minimum image to 1e-12"
          % (__import__("ase").__version__, path, n, pairs, contacts, crossed,
             D))


if __name__ == "__main__":
    main(sys.argv[1])
