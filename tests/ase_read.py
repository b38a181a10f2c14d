"""Read a softdisk state file with ASE (Debian's python3-ase) and check that
ASE sees what softdisk wrote: N, the Lees-Edwards lattice (L, 0, 0),
(offset, L, 0), periodicity, positions, radii and the header keys; and that
ASE's own minimum-image distances on that lattice equal the Lees-Edwards
minimum image of docs/physics.md §4 for every pair in contact.

    /usr/bin/python3 tests/ase_read.py FILE.xyz
"""
import sys

import numpy as np
from ase.geometry import get_distances
from ase.io import read


def main(path):
    atoms = read(path, format="extxyz")
    with open(path) as f:
        lines = f.read().splitlines()
    n = int(lines[0])
    head = lines[1]
    L = float(head.split('Lattice="')[1].split()[0])
    D = float(head.split("offset=")[1].split()[0])
    rows = [line.split() for line in lines[2:2 + n]]
    xy = np.array([[float(r[1]), float(r[2])] for r in rows])
    rad = np.array([float(r[4]) for r in rows])
    assert len(atoms) == n, (len(atoms), n)
    assert np.array_equal(atoms.cell[:], [[L, 0, 0], [D, L, 0], [0, 0, 1]]), atoms.cell
    assert list(atoms.pbc) == [True, True, False], atoms.pbc
    assert np.array_equal(atoms.positions[:, :2], xy)
    assert np.array_equal(atoms.arrays["radius"], rad)
    assert atoms.info["potential"] in ("harmonic", "hertzian"), atoms.info
    assert float(atoms.info["offset"]) == D
    # Contacts by the Lees-Edwards minimum image.
    checked = 0
    for i in range(n):
        dx = xy[i, 0] - xy[:, 0]
        dy = xy[i, 1] - xy[:, 1]
        up, down = dy > L / 2, dy < -L / 2
        dy = np.where(up, dy - L, np.where(down, dy + L, dy))
        dx = np.where(up, dx - D, np.where(down, dx + D, dx))
        dx -= L * np.round(dx / L)
        r = np.hypot(dx, dy)
        js = [j for j in range(i + 1, n) if r[j] < rad[i] + rad[j]]
        if not js:
            continue
        _, d_ase = get_distances(atoms.positions[i:i + 1], atoms.positions[js],
                                 cell=atoms.cell, pbc=atoms.pbc)
        assert np.allclose(d_ase[0], r[js], rtol=0, atol=1e-12), (i, js)
        checked += len(js)
    print("ase_read: ASE %s reads %s: N %d, cell, pbc, positions, radii, keys "
          "exact; %d contact distances equal the Lees-Edwards minimum image"
          % (__import__("ase").__version__, path, n, checked))


if __name__ == "__main__":
    main(sys.argv[1])
