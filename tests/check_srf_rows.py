"""Check every row of an SRF-CPV run: v_par equals the target and sigma_R
meets sigma_R = sqrt(N)/(2L) f - gdot_R/(4D) (docs/physics.md §5), from the
run's own files only (params.ini, series.csv, final.xyz).

    python3 tests/check_srf_rows.py RUNDIR
"""
import csv
import math
import sys

run = sys.argv[1]
params = dict(line.split("#")[0].split("=", 1) for line in open(run + "/params.ini")
              if "=" in line.split("#")[0])
params = {k.strip(): v.strip() for k, v in params.items()}
target = float(params["vpar"])
with open(run + "/final.xyz") as f:
    n = int(f.readline())
    L = float(f.readline().split('Lattice="')[1].split()[0])
rows = list(csv.DictReader(open(run + "/series.csv")))
worst_v = worst_id = scale = bound_v = 0.0
for r in rows:
    f_, v, g, s = (float(r[k]) for k in ("f[eps/r0]", "vpar[r0/t0]",
                                         "gdot_R[1/t0]", "sigma_R[eps/r0^2]"))
    worst_v = max(worst_v, abs(v - target))
    # v_par is a sum of N terms of size |f| (and the target): its rounding
    # is at most N eps (|f| + v_par) in the worst case.
    bound_v = max(bound_v, n * 2.0 ** -52 * (abs(f_) + target))
    worst_id = max(worst_id, abs(s - (math.sqrt(n) / (2 * L) * f_ - g / 4)))
    scale = max(scale, abs(s))
ok = worst_v <= bound_v and worst_id <= 1e-12 * scale
print("check_srf_rows: %d rows, N %d: max |v_par - %g| = %.3g (rounding "
      "bound %.3g), max identity residual %.3g (sigma_R scale %.3g): %s"
      % (len(rows), n, target, worst_v, bound_v, worst_id, scale,
         "ok" if ok else "FAILED"))
sys.exit(0 if ok and rows else 1)
