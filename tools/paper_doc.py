"""docs/paper.md from the run folders of tools/reproduce_paper.py.

Every number written is read from a folder of the run (ensemble.csv,
fit.txt, lengths.csv, corr_t.csv, modulus.txt, packing.xyz, run.txt) or
computed here from them; the paper's numbers are the quoted PAPER values.
Power laws go through tools/powfit (sd_fit_pow). A verdict is one of:
agrees (within 2 standard errors), differs by k standard errors, or not
resolved at this size (no error, or an error larger than half the
paper's value).
"""
import math
import os
import shutil
import subprocess
import sys
import tempfile

# The paper's numbers (critical-yielding-rheology; docs/physics.md §10).
PAPER = {
    "beta_ss": 2.3, "beta_srf": 1.7,
    "dv_ss": 0.67, "dv_srf": 0.75,
    "xi_rate_ss": 0.26, "xi_rate_srf": 0.11,
    "nu_ss": 0.6, "nu_srf": 0.19,
    "eta": 0.93, "z": 2.2, "tstar_xi": 3.5, "df_ss": 0.3,
    "fcinf_p0": 0.071, "fcn_b": 2.2,
}
SS, SRF = "ss", "srf-cpv"


def die(msg):
    sys.stderr.write("paper_doc: %s\n" % msg)
    sys.exit(1)


def num(s):
    try:
        return float(s)
    except ValueError:
        return float("nan")


def fin(x):
    return x is not None and not math.isnan(x) and not math.isinf(x)


def g(x, d=3):
    """x to d significant digits, 'n/a' for none."""
    if not fin(x):
        return "n/a"
    return "%.*g" % (d, x)


def pm(x, e, d=3):
    return "%s ± %s" % (g(x, d), g(e, 2)) if fin(e) else "%s (no error)" % g(x, d)


def read_csv(path):
    """(header, rows) of a softdisk CSV; rows as lists of strings."""
    if not os.path.exists(path):
        return None, []
    head, rows = None, []
    with open(path) as fp:
        for line in fp:
            if line.startswith("#") or not line.strip():
                continue
            w = line.strip().split(",")
            if head is None:
                head = w
            else:
                rows.append(w)
    return head, rows


def column(head, rows, name, nth=0):
    """The values of the nth column whose name is name (or name[unit])."""
    idx = [i for i, h in enumerate(head or [])
           if h == name or h.startswith(name + "[")]
    if len(idx) <= nth:
        return [float("nan")] * len(rows)
    return [num(r[idx[nth]]) for r in rows]


def read_kv(path):
    """{key: value} of a fit.txt (the first size block)."""
    out = {}
    if not os.path.exists(path):
        return out
    with open(path) as fp:
        for line in fp:
            w = line.split(None, 1)
            if line.startswith("#") or len(w) < 2:
                continue
            if w[0] == "n" and "n" in out:
                break
            out[w[0]] = w[1].strip()
    return out


def header_field(xyz, key):
    with open(xyz) as fp:
        fp.readline()
        line = fp.readline()
    if key == "L":
        return num(line.split('Lattice="', 1)[1].split()[0])
    for w in line.split():
        if w.startswith(key + "="):
            return num(w.split("=", 1)[1])
    return float("nan")


def mean_se(xs):
    xs = [x for x in xs if fin(x)]
    n = len(xs)
    if n == 0:
        return float("nan"), float("nan"), 0
    m = sum(xs) / n
    if n < 2:
        return m, float("nan"), n
    v = sum((x - m) ** 2 for x in xs) / (n - 1)
    return m, math.sqrt(v / n), n


def chi2_sf(x, k):
    """P(chi2_k > x) by the regularised upper incomplete gamma."""
    if k <= 0 or not fin(x):
        return float("nan")
    a, xx = k / 2.0, x / 2.0
    if xx <= 0:
        return 1.0
    if xx < a + 1:  # series for P
        term = s = 1.0 / a
        for n in range(1, 500):
            term *= xx / (a + n)
            s += term
            if abs(term) < abs(s) * 1e-15:
                break
        return 1.0 - s * math.exp(-xx + a * math.log(xx) - math.lgamma(a))
    b, c, d = xx + 1 - a, 1e300, 1.0 / (xx + 1 - a)  # continued fraction for Q
    h = d
    for i in range(1, 500):
        an = -i * (i - a)
        b += 2
        d = an * d + b
        d = 1e-300 if abs(d) < 1e-300 else d
        c = b + an / c
        c = 1e-300 if abs(c) < 1e-300 else c
        d = 1.0 / d
        h *= d * c
        if abs(d * c - 1) < 1e-15:
            break
    return math.exp(-xx + a * math.log(xx) - math.lgamma(a)) * h


def verdict(ours, err, paper):
    if not fin(ours):
        return "not measured"
    if not fin(err) or err <= 0:
        return "not resolved at this size (no error)"
    k = abs(ours - paper) / err
    if k > 2:
        return "differs by %.1f standard errors" % k
    if err > 0.5 * abs(paper):
        return ("not resolved at this size (within %.1f errors, but the error "
                "%s is over half the paper's %s)" % (k, g(err, 2), g(paper)))
    return "agrees (%.1f standard errors)" % k


class Doc:
    def __init__(self, args):
        self.a = args
        self.out = args.out
        self.docdir = args.docdir or os.path.join(os.path.dirname(
            os.path.abspath(args.doc)), "paper")
        self.tmp = tempfile.mkdtemp(prefix="paper-doc-")
        self.text = []
        self.pngs = []

    def w(self, s=""):
        self.text.append(s)

    def powfit(self, pts):
        """{b, b_err, b_err_scaled, ...} of y = A x^b (powfit), or None."""
        pts = [p for p in pts if fin(p[0]) and fin(p[1]) and fin(p[2])
               and p[0] > 0 and p[1] > 0 and p[2] > 0]
        if len(pts) < 3:
            return None
        path = os.path.join(self.tmp, "pts.txt")
        with open(path, "w") as fp:
            fp.writelines("%.17g %.17g %.17g\n" % p for p in pts)
        r = subprocess.run([self.a.powfit, path], capture_output=True, text=True)
        if r.returncode != 0:
            return None
        names = r.stdout.splitlines()[0].lstrip("# ").split()[:11]
        vals = r.stdout.splitlines()[1].split()
        out = dict(zip(names, vals))
        for k in ("b", "b_err", "b_err_scaled", "A", "chi2", "dof", "p"):
            out[k] = num(out[k])
        out["n"] = len(pts)
        # The error used: the covariance error, or the one scaled by
        # sqrt(chi2/dof) where the points scatter more than their errors.
        out["err"] = max(out["b_err"], num(out["b_err_scaled"]))
        return out

    def plot(self, name, script, series):
        """gnuplot SCRIPT (with @OUT@ and @Dk@ for data file k) to name.png."""
        os.makedirs(self.docdir, exist_ok=True)
        png = os.path.join(self.docdir, name + ".png")
        for k, rows in enumerate(series):
            path = os.path.join(self.tmp, "%s-%d.dat" % (name, k))
            with open(path, "w") as fp:
                for blk in rows:
                    if not blk:
                        fp.write("nan nan nan\n")
                    fp.writelines(" ".join("%.9g" % v for v in row) + "\n"
                                  for row in blk)
                    fp.write("\n\n")
            script = script.replace("@D%d@" % k, path)
        script = script.replace("@OUT@", png + ".tmp")
        # Log axes labelled 1e-05, 1e-04, ... (no enhanced text for 10^k).
        fmt = []
        for line in script.splitlines():
            w = line.split()
            if w[:2] == ["set", "logscale"]:
                fmt += ["set format %s '%%.0e'" % ax for ax in (w[2] if len(w) > 2 else "xy")]
        script = script.replace("\nplot ", "\n" + "\n".join(fmt) + "\nplot ", 1) if fmt else script
        r = subprocess.run(["gnuplot"], input=script, text=True,
                           capture_output=True)
        if r.returncode != 0:
            die("gnuplot for %s: %s" % (name, r.stderr.strip()))
        os.replace(png + ".tmp", png)
        self.pngs.append(png)
        rel = os.path.relpath(png, os.path.dirname(os.path.abspath(self.a.doc)))
        self.w("![%s](%s)" % (name, rel))
        self.w()


def clauses(data, blocks, names, style):
    """gnuplot plot clauses for the non-empty blocks of a data file."""
    return ", ".join("'%s' index %d u 1:2%s w %s t '%s'" % (
        data, i, ":3" if "error" in style else "", style, n)
        for i, (b, n) in enumerate(zip(blocks, names)) if b)


TERM = "set terminal pngcairo noenhanced size 900,600 font ',11'\nset output '@OUT@'\n"


def load_flow(d, stage, name, phi, pot):
    """The numbers of one flow-curve ensemble folder."""
    dirp = os.path.join(d.out, stage, name)
    head, rows = read_csv(os.path.join(dirp, "ensemble.csv"))
    if not rows:
        return None
    c = {"stage": stage, "name": name, "phi": phi, "pot": pot, "dir": dirp}
    c["n"] = int(column(head, rows, "n")[0])
    c["packings"] = int(max(column(head, rows, "packings")))
    if stage == SS:
        c["rate"] = column(head, rows, "gdot")
        c["s"], c["s_se"] = column(head, rows, "sigma"), column(head, rows, "sigma_se")
    else:
        c["ctl"] = column(head, rows, "vpar")
        c["rate"] = column(head, rows, "gdot_R")
        c["rate_se"] = column(head, rows, "gdot_R_se")
        c["s"], c["s_se"] = column(head, rows, "f"), column(head, rows, "f_se")
        c["sR"], c["sR_se"] = column(head, rows, "sigma_R"), column(head, rows, "sigma_R_se")
        c["pp0"] = column(head, rows, "p_over_p0")
    c["dv"], c["dv_se"] = (column(head, rows, "rms_nonaffine_speed"),
                           column(head, rows, "rms_nonaffine_speed_se"))
    fit = read_kv(os.path.join(dirp, "fit.txt"))
    c["beta"], c["sc"] = num(fit.get("hb_beta", "nan")), num(fit.get("hb_sc", "nan"))
    c["chi2"], c["dof"] = num(fit.get("hb_chi2", "nan")), num(fit.get("hb_dof", "nan"))
    # The error used: the larger of the bootstrap over packings and the
    # covariance error scaled by sqrt(chi2/dof) when that exceeds 1 (a
    # law the points scatter about more than their errors allow); with a
    # handful of packings the bootstrap alone can be far too small.
    red = c["chi2"] / c["dof"] if fin(c["chi2"]) and c["dof"] > 0 else float("nan")
    sf = math.sqrt(max(1.0, red)) if fin(red) else 1.0
    for q in ("beta", "sc"):
        boot = num(fit.get("hb_%s_boot" % q, "nan"))
        cov = num(fit.get("hb_%s_cov" % q, "nan")) * sf
        c[q + "_boot"], c[q + "_covs"] = boot, cov
        have = [x for x in (boot, cov) if fin(x)]
        c[q + "_err"] = max(have) if have else float("nan")
    c["boot_ok"] = fit.get("hb_bootstrap_ok", "n/a")
    c["warnings"] = []
    sp = os.path.join(dirp, "summary.txt")
    if os.path.exists(sp):
        with open(sp) as fp:
            c["warnings"] = [ln.strip() for ln in fp if "warning" in ln]
    _, frows = read_csv(os.path.join(dirp, "failures.txt"))
    c["failed"] = len(frows)
    g0, vs, p0, L = [], [], [], []
    from reproduce_paper import packings
    for _, _, sd in packings(dirp):
        mp = os.path.join(sd, "modulus.txt")
        if os.path.exists(mp):
            with open(mp) as fp:
                for line in fp:
                    w = line.split()
                    if w[:1] == ["G0"]:
                        g0.append(num(w[1]))
                    elif w[:1] == ["V_s"]:
                        vs.append(num(w[1]))
        pk = os.path.join(sd, "packing.xyz")
        if os.path.exists(pk):
            p0.append(header_field(pk, "p0"))
            L.append(header_field(pk, "L"))
    c["G0"], c["G0_se"], c["nmod"] = mean_se(g0)
    c["Vs"], c["Vs_se"], _ = mean_se(vs)
    c["p0"], c["p0_se"], _ = mean_se(p0)
    c["L"] = mean_se(L)[0]
    lh, lr = read_csv(os.path.join(dirp, "lengths.csv"))
    c["len_rate"] = column(lh, lr, "rate")
    c["xi"], c["xi_err"] = column(lh, lr, "xi"), column(lh, lr, "xi_cov")
    c["t1e"], c["t1e_err"] = column(lh, lr, "tstar_1e"), column(lh, lr, "tstar_1e_err")
    c["corr_r"] = curves(os.path.join(dirp, "corr_r.csv"))
    c["corr_t"] = curves(os.path.join(dirp, "corr_t.csv"))
    return c


def curves(path):
    """{rate: [(x, G2, se)]} of an ensemble's corr_r.csv or corr_t.csv."""
    head, rows = read_csv(path)
    out = {}
    for r in rows:
        out.setdefault(num(r[1]), []).append((num(r[3]), num(r[4]), num(r[5])))
    return out


def tstar_rel(curve):
    """t* of G2(t) measured from its plateau: G_inf the mean of the last
    quarter of lags, t* where (G2 - G_inf)/(1 - G_inf) first falls to 1/e
    (linear between lags), its error the G2 error there over the slope."""
    if len(curve) < 8:
        return float("nan"), float("nan"), float("nan")
    tail = curve[-max(2, len(curve) // 4):]
    ginf = sum(p[1] for p in tail) / len(tail)
    if ginf >= 1 / math.e or ginf <= -1:
        return float("nan"), float("nan"), ginf
    lvl = ginf + (1 - ginf) / math.e
    for (t0, g0, e0), (t1, g1, e1) in zip(curve, curve[1:]):
        if g0 > lvl >= g1 and g0 > g1:
            t = t0 + (g0 - lvl) * (t1 - t0) / (g0 - g1)
            slope = (g0 - g1) / (t1 - t0)
            return t, max(e0, e1) / slope, ginf
    return float("nan"), float("nan"), ginf


def load_sweep(d, stage, name, phi):
    dirp = os.path.join(d.out, stage, name)
    head, rows = read_csv(os.path.join(dirp, "ensemble.csv"))
    if not rows:
        return None
    c = {"phi": phi, "dir": dirp}
    for k in ("n", "packings", "found", "converged", "fc", "fc_se",
              "fc_over_p0", "fc_over_p0_se", "p0", "p0_se"):
        c[k] = column(head, rows, k)
    c["fit"] = read_kv(os.path.join(dirp, "fit.txt"))
    return c


def wmean(vals):
    """Weighted mean, its error, chi2, dof and p over [(x, err)]."""
    vals = [(x, e) for x, e in vals if fin(x) and fin(e) and e > 0]
    if not vals:
        return float("nan"), float("nan"), float("nan"), 0, float("nan")
    wsum = sum(1 / e ** 2 for _, e in vals)
    m = sum(x / e ** 2 for x, e in vals) / wsum
    chi2 = sum(((x - m) / e) ** 2 for x, e in vals)
    dof = len(vals) - 1
    return m, math.sqrt(1 / wsum), chi2, dof, chi2_sf(chi2, dof) if dof else float("nan")


def label(c):
    return "%s φ = %g %s" % ("SS" if c["stage"] == SS else "SRF-CPV", c["phi"], c["pot"])


def section_header(d, runs):
    d.w("# The paper, figure by figure")
    d.w()
    d.w("<!-- generated by tools/reproduce_paper.py doc; do not edit -->")
    d.w()
    wall = sum(num(r.get("wall", "nan")) for r in runs)
    root = os.path.dirname(os.path.dirname(os.path.abspath(__file__)))
    d.w("Made by `make reproduce-paper PROFILE=%s` (tools/reproduce_paper.py), "
        "from the run folders of `%s`, %.0f s (%.2f h) of wall time in all "
        "(with whatever else the machine ran meanwhile), in %d "
        "invocation(s) (-dirty marks a checkout with local changes): %s."
        % (d.a.profile, os.path.relpath(os.path.abspath(d.out), root), wall,
           wall / 3600, len(runs),
           "; ".join("commit %s, %s s on %s processes, ended %s" % (
               r.get("commit", "?"), r.get("wall", "?"), r.get("jobs", "?"),
               r.get("end", "?")) for r in runs)))
    from reproduce_paper import commit
    d.w("This document was written from those folders at commit %s." % commit())
    d.w()
    if getattr(d, "interrupted", 0) > 0:
        d.w("%d earlier invocation(s) were interrupted before their end: "
            "their wall time is not in the sum above (their finished members "
            "were reused)." % d.interrupted)
        d.w()
    if d.a.profile == "ci":
        d.w("**PROFILE=ci**: boxes of 64 to 192 disks and runs a few hundred t0 "
            "long. These numbers exercise every stage of the pipeline; they "
            "are not measurements of the paper's physics, and every verdict "
            "below is at this size.")
        d.w()
    d.w("Each section: the paper's claim and number, ours with its error "
        "(errors from the scatter over packings unless said otherwise), "
        "the plot, and a verdict — *differs by k standard errors* (k > 2), "
        "*agrees* (within 2), or *not resolved at this size* (no error, or "
        "within 2 errors that are over half the paper's value). Exponents of "
        "power laws (tools/powfit, weighted least squares on the packing "
        "errors) carry their covariance error, times √(χ²/dof) where that "
        "exceeds 1. The figure "
        "files are docs/paper/fig*.ini; docs/paper/profile-*.ini change only "
        "sizes, seeds and run lengths.")
    d.w()
    d.w("**Running it.** `make reproduce-paper PROFILE=local` (this document), "
        "`PROFILE=ci` (every stage in about a minute, into build/; .ci/run "
        "runs it), `PROFILE=paper` (the paper's sizes and ensemble counts). "
        "`DRY_RUN=1` prints every ensemble's member count and core-hours from "
        "a speed measured on the spot, and runs nothing. On a cluster, "
        "`make reproduce-paper PROFILE=paper PAPER_MPIRUN='mpirun -n 64'` runs "
        "each ensemble under `softdisk-mpi` (docs/ensemble.md); the shear-"
        "reversal runs, modulus, corr and mips go as processes on the node "
        "that runs make. A rerun resumes: finished members are skipped, "
        "unfinished ones continue from their checkpoints.")
    d.w()


def section_fig1(d, sweeps, flows, fstars):
    d.w("## Fig. 1: the f–φ phase diagram of SRF")
    d.w()
    d.w("Paper: three regions above φ_J = 0.843 bounded by f_c (below it a "
        "solid) and f* (above it phase separation), at N = 16384; the "
        "liquid window between them shrinks toward jamming. Its text gives "
        "no f_c(φ) or f*(φ) value to compare with. Ours: f_c by `softdisk "
        "fc-sweep` (SRF-CSF, harmonic) over packings at each φ, beside f_c "
        "of the SRF-CPV Herschel-Bulkley fits at the same φ; f* from the "
        "SRF-CSF runs above f_c (Fig. 2 below), by the equal-probability "
        "rule and by the pressure rule.")
    d.w()
    d.w("| φ | N | packings | converged | f_c [ε/r0] | f_c/(p0 r0) | p0 [ε/r0²] | f* (P(\\|v\\|)) [ε/r0] | f* (pressure) [ε/r0] | f_c of SRF-CPV (HB, same φ) |")
    d.w("|---|---|---|---|---|---|---|---|---|---|")
    lo, up, upp, win = [], [], [], []
    for s in sweeps:
        cpv = [c for c in flows if c["stage"] == SRF and c["pot"] == "harmonic"
               and c["phi"] == s["phi"]]
        hb = ("%s (N = %d; %s from the sweep's)" % (
            pm(cpv[0]["sc"], cpv[0]["sc_err"]), cpv[0]["n"],
            kdiff(cpv[0]["sc"], cpv[0]["sc_err"], s["fc"][0], s["fc_se"][0]))
              if cpv else "–")
        fs = [c for c in fstars if c["phi"] == s["phi"] and "skip" not in c]
        fv = fp_ = "–"
        if fs:
            c = fs[0]
            fstar_numbers(c)
            fv = ("%s (between %s and %s)" % (g(c["fstar_v"]), g(c["fstar_v_br"][0]),
                                              g(c["fstar_v_br"][1]))
                  if fin(c["fstar_v"]) else c["fstar_note"])
            fp_ = ("%s (between %s and %s)" % (g(c["fstar_p"]), g(c["fstar_p_br"][0]),
                                               g(c["fstar_p_br"][1]))
                   if fin(c["fstar_p"]) else c["fstar_p_note"])
            if fin(c["fstar_p"]):
                upp.append((s["phi"], c["fstar_p"], 0))
            if fin(c["fstar_v"]):
                up.append((s["phi"], c["fstar_v"], 0))
                win.append((s["phi"], c["fstar_v"] - s["fc"][0],
                            (c["fstar_v"] - s["fc"][0]) / s["p0"][0]))
        d.w("| %g | %d | %d | %d | %s | %s | %s | %s | %s | %s |" % (
            s["phi"], s["n"][0], s["packings"][0], s["converged"][0],
            pm(s["fc"][0], s["fc_se"][0]), pm(s["fc_over_p0"][0], s["fc_over_p0_se"][0]),
            g(s["p0"][0]), fv, fp_, hb))
        lo.append((s["phi"], s["fc"][0], s["fc_se"][0]))
    d.w()
    nconv = sum(s["converged"][0] for s in sweeps)
    npk = sum(s["packings"][0] for s in sweeps)
    if nconv < npk:
        d.w("%d of %d sweeps are not converged in their time limit: those "
            "f_c are lower bounds (docs/sweep.md), and so are the means."
            % (npk - nconv, npk))
        d.w()
    if lo:
        d.plot("fig1-phase", TERM + "set xlabel 'phi'\nset ylabel 'f [eps/r0]'\n"
               "set logscale y\nset key top left\n"
               "set label 'solid (below f_c)' at graph 0.55, graph 0.06\n"
               "set label 'phase separation (above f*)' at graph 0.05, graph 0.8\n"
               "plot '@D0@' u 1:2:3 w yerrorlines pt 7 t 'f_c (fc-sweep%s)'" % (
                   ", lower bounds" if nconv < npk else "")
               + (", '@D1@' u 1:2 w lp pt 5 t 'f* (P(|v|) equal weights)'" if up else "")
               + (", '@D2@' u 1:2 w lp pt 9 t 'f* (half the packings p/p0 > 1.05)'"
                  if upp else "") + "\n", [[lo], [up], [upp]])
    if len(win) >= 2:
        win.sort()
        d.w("The liquid window f* − f_c (equal-probability f*) from φ = %g to "
            "%g: %s ε/r0; in units of p0 r0: %s. Verdict on \"shrinks toward "
            "jamming\", on the paper's axes (f in force units against φ): %s; "
            "in units of p0 r0, which itself vanishes at jamming, it %s. The "
            "window at the smallest φ against the largest, without errors: "
            "f* has only the resolution of the f grid above." % (
                win[0][0], win[-1][0],
                ", ".join("%s at %g" % (g(w_), p_) for p_, w_, _ in win),
                ", ".join("%s at %g" % (g(r_), p_) for p_, _, r_ in win),
                "agrees (it shrinks)" if win[0][1] < win[-1][1] else
                "differs (it does not shrink)",
                "shrinks too" if win[0][2] < win[-1][2] else "grows"))
    else:
        d.w("The liquid window needs f* at two φ or more: not measured.")
    d.w()
    renders(d, sweeps, fstars)


def renders(d, sweeps, fstars):
    """Fig. 1b-d: softdisk render color=speed below f_c, between, above f*."""
    fs = [c for c in fstars if "skip" not in c and c["runs"]]
    fs = [c for c in fs if c["phi"] == 0.925] or fs
    sw = [s for s in sweeps if fs and s["phi"] == fs[0]["phi"]]
    if not fs or not sw:
        d.w("Fig. 1b–d renders: no SRF-CSF runs above f_c to draw.")
        d.w()
        return
    c, s = fs[0], sw[0]
    seed_dir = os.path.join(s["dir"], "n-%d" % s["n"][0], "seed-1", "states")
    solid = None
    if os.path.isdir(seed_dir):
        best = None
        for f in os.listdir(seed_dir):
            if "bracket" in f or not f.endswith(".xyz"):
                continue
            fv = num(f.rsplit("-f", 1)[1][:-4])
            if fv <= s["fc"][0] + 1e-12 and (best is None or fv > best[0]):
                best = (fv, os.path.join(seed_dir, f))
        solid = best
    seed1 = sorted((r for r in c["runs"] if "/seed-1/" in r["dir"]), key=lambda r: r["f"])
    liquid = [r for r in seed1 if not r["sep"] and r["state"] == "flowing"]
    gas = [r for r in seed1 if r["sep"]]
    picks = []
    if solid:
        picks.append(("solid", solid[1], solid[0], "below f_c (the fc-sweep's "
                      "state at f = %s, seed 1)" % g(solid[0])))
    if liquid:
        picks.append(("liquid", os.path.join(liquid[0]["dir"], "final.xyz"), liquid[0]["f"],
                      "between f_c and f* (f = %s, seed 1, not separated)" % g(liquid[0]["f"])))
    if gas:
        picks.append(("separated", os.path.join(gas[-1]["dir"], "final.xyz"), gas[-1]["f"],
                      "above f* (f = %s, seed 1, p/p0 > 1.05)" % g(gas[-1]["f"])))
    d.w("Fig. 1b–d at φ = %g (`softdisk render color=speed`, |v_i| = |F_i + f n_i| "
        "in r0/t0):" % c["phi"])
    d.w()
    for tag, xyz, f, what in picks:
        png = os.path.join(d.docdir, "fig1-render-%s.png" % tag)
        # Rendered among the temporary files (its PIC.dat and PIC.gp stay
        # there), the PNG alone moved beside the document.
        tmp = os.path.join(d.tmp, "fig1-render-%s.png" % tag)
        r = subprocess.run([d.a.bin, "render", xyz, "color=speed", "f=%.17g" % f,
                            "out=" + tmp], capture_output=True, text=True)
        if r.returncode != 0:
            d.w("- %s: render failed: %s" % (what, r.stderr.strip()))
            continue
        os.makedirs(d.docdir, exist_ok=True)
        shutil.move(tmp, png)
        d.pngs.append(png)
        rel = os.path.relpath(png, os.path.dirname(os.path.abspath(d.a.doc)))
        d.w("- %s: ![%s](%s)" % (what, tag, rel))
    missing = {"solid", "liquid", "separated"} - set(p[0] for p in picks)
    if missing:
        d.w("- no state for: %s (none of seed 1's runs is in that region)" % ", ".join(sorted(missing)))
    d.w()


def kdiff(a, ea, b, eb):
    e = math.hypot(ea, eb) if fin(ea) and fin(eb) else float("nan")
    if not fin(a) or not fin(b) or not fin(e) or e == 0:
        return "difference not resolved"
    return "%.1f standard errors" % (abs(a - b) / e)


def section_fig2(d, fstars):
    d.w("## Fig. 2: P(|v|) around f*")
    d.w()
    d.w("Paper: P(|v|), the distribution of the mean speed over samples, is "
        "bimodal at f* = 0.137 p0 r0 (N = 16384, φ = 0.925, harmonic): a "
        "liquid mode and a nucleated one; one mode below and above. Ours: "
        "`softdisk mips` of the SRF-CSF runs (docs/mips.md): Otsu's threshold "
        "on the pooled log speeds, f* where the fast-mode weight crosses 1/2; "
        "beside it the pressure rule, f* where half the packings reach "
        "p/p0 > 1.05.")
    d.w()
    fs = [c for c in fstars if "skip" not in c]
    for c in fstars:
        if "skip" in c:
            d.w("φ = %g: %s." % (c["phi"], c["skip"]))
            d.w()
    if not fs:
        return
    c = ([x for x in fs if x["phi"] == 0.925] or fs)[0]
    fstar_numbers(c)
    d.w("At φ = %g (N = %d, %d packings, f_c = %s, p0 = %s): pooled bimodality "
        "%s; speed threshold %s; f* (equal probability) = %s; f* (pressure) "
        "= %s." % (c["phi"], c["n"], c["packings"], g(c["fc"]), g(c["p0"]),
                   c["lines"].get("pooled_bimodality", "n/a").split("(")[0].strip(),
                   c["lines"].get("speed_threshold", "n/a").split("(")[0].strip(),
                   c["fstar_note"].split("(")[0].strip() if not fin(c["fstar_v"])
                   else "%s ε/r0 = %s p0 r0" % (g(c["fstar_v"]), g(c["fstar_v"] / c["p0"])),
                   "%s ε/r0 = %s p0 r0" % (g(c["fstar_p"]), g(c["fstar_p"] / c["p0"]))
                   if fin(c["fstar_p"]) else c["fstar_p_note"]))
    d.w()
    if fin(c["fstar_v"]):
        lo, hi = c["fstar_v_br"]
        e = (hi - lo) / 2 / c["p0"]
        d.w("Against the paper's f*/(p0 r0) = 0.137: ours %s (half the bracket "
            "as its error, the f grid's resolution): %s. The paper's force "
            "scale is not pinned down (docs/physics.md §9.8); (f* − f_c)/(p0 r0) "
            "= %s against the paper's 0.137 − 0.071 = 0.066: %s." % (
                pm(c["fstar_v"] / c["p0"], e), verdict(c["fstar_v"] / c["p0"], e, 0.137),
                pm((c["fstar_v"] - c["fc"]) / c["p0"], e),
                verdict((c["fstar_v"] - c["fc"]) / c["p0"], e, 0.066)))
        d.w()
    hist = pdf_v(c)
    if hist:
        d.plot("fig2-pv", TERM + "set logscale x\nset xlabel 'mean speed |v| [r0/t0]'\n"
               "set ylabel 'P(log10 |v|)'\nset key top left\nplot "
               + clauses("@D0@", [h for _, h in hist], ["f = %s" % g(f) for f, _ in hist], "lp")
               + "\n", [[h for _, h in hist]])


def pdf_v(c):
    """Per f: the histogram of log10 mean speed of every sample after the
    transient, pooled over the packings (24 bins over the pooled range)."""
    trans = num(c["cfg"]["keys"].get("transient", "0"))
    per = {}
    for sd, r in c["members"]:
        head, rows = read_csv(os.path.join(sd, r, "series.csv"))
        if not rows:
            continue
        t, v = column(head, rows, "t"), column(head, rows, "mean_speed")
        per.setdefault(r, []).extend(math.log10(x) for ti, x in zip(t, v)
                                     if ti >= trans and x > 0)
    allv = [x for vs in per.values() for x in vs]
    if not allv:
        return []
    lo, hi = min(allv), max(allv) + 1e-12
    nb = 24
    out = []
    for r, vs in sorted(per.items(), key=lambda kv: num(kv[0][5:])):
        h = [0] * nb
        for x in vs:
            h[min(nb - 1, int((x - lo) / (hi - lo) * nb))] += 1
        w = (hi - lo) / nb
        out.append((num(r[5:]), [(10 ** (lo + (i + 0.5) * w), h[i] / (len(vs) * w))
                                 for i in range(nb)]))
    return out


def flow_table(d, cs):
    d.w("β and s_c carry the larger of two errors: the bootstrap over whole "
        "packings and the covariance error, times √(χ²/dof) where that "
        "exceeds 1; both are in the β column as (boot; cov·√(χ²/dof)). With 4 "
        "packings the bootstrap has few distinct resamples and alone would "
        "understate the error.")
    d.w()
    d.w("| configuration | N | packings | β (boot; cov·√(χ²/dof)) | s_c | χ²/dof | G0 [ε/r0²] | V_s [r0/t0] | p0 [ε/r0²] | s_c reduced | warnings |")
    d.w("|---|---|---|---|---|---|---|---|---|---|---|")
    for c in cs:
        red = (c["sc"] / c["G0"], abs(c["sc_err"] / c["G0"])) if c["stage"] == SS else \
            (c["sc"] / c["p0"], abs(c["sc_err"] / c["p0"]))
        c["sc_red"], c["sc_red_err"] = red
        d.w("| %s | %d | %d | %s | %s | %s/%s | %s | %s | %s | %s %s | %s |" % (
            label(c), c["n"], c["packings"], "%s (%s; %s)" % (
                pm(c["beta"], c["beta_err"]), g(c["beta_boot"], 2), g(c["beta_covs"], 2)),
            pm(c["sc"], c["sc_err"]), g(c["chi2"]), g(c["dof"]),
            pm(c["G0"], c["G0_se"]), pm(c["Vs"], c["Vs_se"]), g(c["p0"]),
            pm(*red), "σ_c/G0" if c["stage"] == SS else "f_c/(p0 r0)",
            "; ".join(w.split(":", 1)[0].replace("warning ", "") for w in c["warnings"]) or "–"))
    d.w()


def flow_plots(d, cs, stage):
    tag = "ss" if stage == SS else "srf-cpv"
    sl, rl = ("sigma [eps/r0^2]", "gdot [1/t0]") if stage == SS else \
        ("f [eps/r0]", "gdot_R [1/t0]")
    raw, hb, col = [], [], []
    names = []
    for c in cs:
        raw.append([(c["s"][i], c["rate"][i], c["s_se"][i]) for i in range(len(c["s"]))])
        hb.append([(c["s"][i] - c["sc"], c["rate"][i], c["s_se"][i])
                   for i in range(len(c["s"])) if c["s"][i] - c["sc"] > 0])
        scale = c["G0"] if stage == SS else c["p0"]
        col.append([(c["s"][i] / scale, c["rate"][i] / c["Vs"], c["s_se"][i] / scale)
                    for i in range(len(c["s"]))])
        names.append(label(c))
    plots = clauses("@D0@", raw, names, "xerrorlines")
    hbplots = clauses("@D0@", hb, names, "xerrorlines")
    d.plot("fig3-%s-raw" % tag, TERM + "set logscale y\nset format y '%%.0e'\n"
           "set xlabel '%s'\nset ylabel '%s'\nset key top left\nplot %s\n"
           % (sl, rl, plots), [raw])
    d.plot("fig3-%s-hb" % tag, TERM + "set logscale xy\nset xlabel '%s - s_c'\n"
           "set ylabel '%s'\nset key top left\nplot %s\n"
           % (sl.split()[0], rl, hbplots), [hb])
    xl = "sigma/G0" if stage == SS else "f/(p0 r0)"
    d.plot("fig3-%s-collapse" % tag, TERM + "set logscale y\nset xlabel '%s'\n"
           "set ylabel '%s r0/V_s'\nset key top left\nplot %s\n"
           % (xl, rl.split()[0], plots), [col])


def section_fig3(d, flows):
    d.w("## Fig. 3: flow curves, Herschel-Bulkley exponents and the collapse")
    d.w()
    d.w("Paper: γ̇ ~ (σ − σ_c)^β with β ≈ %g in SS and γ̇^R ~ (f − f_c)^β with "
        "β ≈ %g in SRF, each the same for every φ and both potentials; the "
        "curves collapse in σ/G0 against γ̇ r0/V_s (SS) and f/(p0 r0) against "
        "γ̇^R r0/V_s (SRF). Ours: `softdisk ensemble` per configuration, the "
        "fit of the means over packings with the bootstrap over whole "
        "packings (docs/ensemble.md); G0 and V_s from `softdisk modulus` of "
        "the same packings (mean ± standard error)." % (PAPER["beta_ss"], PAPER["beta_srf"]))
    d.w()
    groups = {}
    for stage in (SS, SRF):
        cs = [c for c in flows if c["stage"] == stage]
        if not cs:
            continue
        d.w("### %s" % ("Simple shear" if stage == SS else "SRF at constant parallel velocity"))
        d.w()
        flow_table(d, cs)
        flow_plots(d, cs, stage)
        m, e, chi2, dof, p = wmean([(c["beta"], c["beta_err"]) for c in cs])
        groups[stage] = (m, e)
        paper = PAPER["beta_ss" if stage == SS else "beta_srf"]
        d.w("**β is the same within the driving**: the weighted mean over the "
            "%d configurations is %s, χ² = %s for %d degrees of freedom, "
            "p = %s: %s." % (len(cs), pm(m, e), g(chi2), dof, g(p, 2),
                             "consistent with one β" if fin(p) and p >= 0.01 else
                             ("the configurations differ" if fin(p) else "not testable")))
        d.w("Against the paper's β ≈ %g: %s." % (paper, verdict(m, e, paper)))
        r, re_, rc, rd, rp = wmean([(c["sc_red"], c["sc_red_err"]) for c in cs])
        d.w("The collapse: the reduced threshold (%s) over the configurations "
            "is %s, χ² = %s for %d dof, p = %s (%s)." % (
                "σ_c/G0" if stage == SS else "f_c/(p0 r0)", pm(r, re_), g(rc), rd,
                g(rp, 2), "one value: the thresholds collapse" if fin(rp) and rp >= 0.01
                else "they do not collapse within errors" if fin(rp) else "not testable"))
        d.w()
    if SS in groups and SRF in groups:
        (a, ea), (b, eb) = groups[SS], groups[SRF]
        e = math.hypot(ea, eb)
        d.w("**β differs between the drivings**: β_SS − β_SRF = %s (paper: %g − %g "
            "= %g), %s from zero; against the paper's difference: %s." % (
                pm(a - b, e), PAPER["beta_ss"], PAPER["beta_srf"],
                PAPER["beta_ss"] - PAPER["beta_srf"],
                "%.1f standard errors" % (abs(a - b) / e) if fin(e) and e > 0 else "not resolved",
                verdict(a - b, e, PAPER["beta_ss"] - PAPER["beta_srf"])))
        d.w()
    return groups


def pick(flows, stage, phi=0.925, pot=None):
    cs = [c for c in flows if c["stage"] == stage and (pot is None or c["pot"] == pot)]
    exact = [c for c in cs if c["phi"] == phi]
    return exact or sorted(cs, key=lambda c: -c["phi"])[:1]


def section_fig4(d, flows):
    d.w("## Fig. 4: the random stress and the velocity fluctuations")
    d.w()
    d.w("**a)** Paper: σ^R − σ^R_c ∝ f − f_c with σ^R_c = √N/(2L) f_c "
        "(φ = 0.925, both potentials). σ^R = √N/(2L) f − γ̇^R/(4D) holds "
        "exactly in every sample (docs/physics.md; tested), so the slope "
        "tests that γ̇^R/4 vanishes faster than f − f_c. Ours: a power law "
        "y = A x^b through the ensemble means (f_c from the HB fit).")
    d.w()
    d.w("| configuration | b (power of f − f_c) | χ²/dof | verdict against 1 |")
    d.w("|---|---|---|---|")
    series, snames = [], []
    for pot in ("harmonic", "hertzian"):
        for c in pick(flows, SRF, pot=pot):
            src = math.sqrt(c["n"]) / (2 * c["L"]) * c["sc"]
            pts = [(c["s"][i] - c["sc"], c["sR"][i] - src, c["sR_se"][i])
                   for i in range(len(c["s"]))]
            fit = d.powfit(pts)
            series.append([p for p in pts if p[0] > 0 and p[1] > 0])
            snames.append("%s phi = %g" % (pot, c["phi"]))
            c["sR_fit"] = fit
            if fit:
                d.w("| %s | %s | %s/%d | %s |" % (label(c), pm(fit["b"], fit["err"]),
                                                  g(fit["chi2"]), fit["dof"],
                                                  verdict(fit["b"], fit["err"], 1.0)))
            else:
                d.w("| %s | no fit (fewer than 3 points above f_c) | – | not measured |" % label(c))
    d.w()
    if any(series):
        d.plot("fig4-sigmaR", TERM + "set logscale xy\nset xlabel 'f - f_c [eps/r0]'\n"
               "set ylabel 'sigma_R - sigma_R_c [eps/r0^2]'\nset key top left\nplot "
               + clauses("@D0@", series, ["SRF-CPV " + n for n in snames],
                         "yerrorlines") + "\n",
               [series])
    d.w("**b)** Paper: rms δv ~ γ̇^%g (SS) and ~ (γ̇^R)^%g (SRF), Hertzian, "
        "φ = 0.925. Ours: a power law through the ensemble means of "
        "rms_nonaffine_speed against the rate, every configuration." % (
            PAPER["dv_ss"], PAPER["dv_srf"]))
    d.w()
    d.w("| configuration | exponent of rms δv | χ²/dof | paper | verdict |")
    d.w("|---|---|---|---|---|")
    series, names = [], []
    for c in flows:
        pts = [(c["rate"][i], c["dv"][i], c["dv_se"][i]) for i in range(len(c["dv"]))]
        fit = d.powfit(pts)
        paper = PAPER["dv_ss" if c["stage"] == SS else "dv_srf"]
        if fit:
            d.w("| %s | %s | %s/%d | %g | %s |" % (label(c), pm(fit["b"], fit["err"]),
                                                   g(fit["chi2"]), fit["dof"], paper,
                                                   verdict(fit["b"], fit["err"], paper)))
        if c["pot"] == "hertzian" and c in pick(flows, c["stage"], pot="hertzian"):
            series.append(pts)
            names.append(label(c))
    d.w()
    if series:
        d.plot("fig4-dv", TERM + "set logscale xy\nset xlabel 'gdot or gdot_R [1/t0]'\n"
               "set ylabel 'rms dv [r0/t0]'\nset key top left\nplot "
               + clauses("@D0@", series, names, "yerrorlines") + "\n", [series])


def lengths_of(c):
    """Per rate of lengths.csv: (rate, s - s_c, xi, xi_err, t*, t*_err)."""
    out = []
    ctl = c["rate"] if c["stage"] == SS else c["ctl"]
    for j, r in enumerate(c["len_rate"]):
        i = min(range(len(ctl)), key=lambda k: abs(ctl[k] - r)) if ctl else None
        if i is None or abs(ctl[i] - r) > 1e-9 * abs(r):
            continue
        if c["stage"] == SS:
            t, te = c["t1e"][j], c["t1e_err"][j]
        else:
            t, te, _ = tstar_rel(c["corr_t"].get(r, []))
        out.append((c["rate"][i], c["s"][i] - c["sc"], c["xi"][j], c["xi_err"][j], t, te,
                    ctl[i]))
    return out


def section_fig5(d, flows):
    d.w("## Fig. 5: G2(x), G2(t), ξ and t*")
    d.w()
    d.w("Paper: ξ ~ γ̇^−%g ~ (σ − σ_c)^−%g (SS), ξ^R ~ (γ̇^R)^−%g ~ "
        "(f − f_c)^−%g (SRF); t* ~ γ̇^−η with η ≈ %g in both. Ours: G2 of "
        "every member (softdisk corr, dr = 0.5 r0) averaged over packings, "
        "ξ from G2(r) ~ A exp(−r/ξ) for r ≥ 2 r0; in SS t* where G2(t) "
        "crosses 1/e. In SRF G2(t) levels off at a plateau G_∞ > 0 (the "
        "directions n_i are quenched, so part of δv never decorrelates): "
        "t* is where (G2 − G_∞)/(1 − G_∞) crosses 1/e, with G_∞ the mean of "
        "the last quarter of the lags and the error the G2 error at the "
        "crossing over the slope there." % (PAPER["xi_rate_ss"], PAPER["nu_ss"],
                                             PAPER["xi_rate_srf"], PAPER["nu_srf"],
                                             PAPER["eta"]))
    d.w()
    d.w("| configuration | ξ ~ rate^−a: a | ξ ~ (s − s_c)^−ν: ν | t* ~ rate^−η: η | t* ~ (s − s_c)^−w: w | ξ range [r0] | L [r0] |")
    d.w("|---|---|---|---|---|---|---|")
    for c in flows:
        L = lengths_of(c)
        fa = d.powfit([(p[0], p[2], p[3]) for p in L])
        fn = d.powfit([(p[1], p[2], p[3]) for p in L])
        ft = d.powfit([(p[0], p[4], p[5]) for p in L])
        fw = d.powfit([(p[1], p[4], p[5]) for p in L])
        c["w"] = (-fw["b"], fw["err"]) if fw else (float("nan"),) * 2
        c["a"] = (-fa["b"], fa["err"]) if fa else (float("nan"),) * 2
        c["nu"] = (-fn["b"], fn["err"]) if fn else (float("nan"),) * 2
        c["eta"] = (-ft["b"], ft["err"]) if ft else (float("nan"),) * 2
        xis = [p[2] for p in L if fin(p[2])]
        c["xi_max"] = max(xis) if xis else float("nan")
        d.w("| %s | %s | %s | %s | %s | %s–%s | %s |" % (
            label(c), pm(*c["a"]), pm(*c["nu"]), pm(*c["eta"]), pm(*c["w"]),
            g(min(xis) if xis else float("nan")), g(c["xi_max"]), g(c["L"])))
    d.w()
    for stage in (SS, SRF):
        cs = [c for c in flows if c["stage"] == stage]
        if not cs:
            continue
        pre = "ss" if stage == SS else "srf"
        a = wmean([c["a"] for c in cs])
        nu = wmean([c["nu"] for c in cs])
        eta = wmean([c["eta"] for c in cs])
        d.w("%s, weighted over configurations: a = %s (paper %g: %s), ν = %s "
            "(paper %g: %s), η = %s (paper %g: %s)." % (
                "SS" if stage == SS else "SRF-CPV",
                pm(a[0], a[1]), PAPER["xi_rate_" + pre], verdict(a[0], a[1], PAPER["xi_rate_" + pre]),
                pm(nu[0], nu[1]), PAPER["nu_" + pre], verdict(nu[0], nu[1], PAPER["nu_" + pre]),
                pm(eta[0], eta[1]), PAPER["eta"], verdict(eta[0], eta[1], PAPER["eta"])))
        d.w()
        c = pick(flows, stage, pot="hertzian")
        c = c[0] if c else cs[0]
        for kind, key, xl in (("r", "corr_r", "r [r0]"), ("t", "corr_t", "t [t0]")):
            cur = c[key]
            rates = sorted(cur)
            if not rates:
                continue
            raw = [[(p[0], p[1], p[2]) for p in cur[r]] for r in rates]
            scl = []
            for r in rates:
                j = min(range(len(c["len_rate"])), key=lambda k: abs(c["len_rate"][k] - r))
                if kind == "r":
                    s = c["xi"][j]
                else:
                    s = (c["t1e"][j] if stage == SS else tstar_rel(cur[r])[0])
                scl.append([(p[0] / s, p[1], p[2]) for p in cur[r]] if fin(s) and s > 0 else [])
            plots = clauses("@D0@", raw, ["rate %g" % r for r in rates], "lp")
            plots1 = clauses("@D1@", scl, ["rate %g" % r for r in rates], "lp")
            if not plots1:
                d.w("(%s: no rate has a %s, so G2(%s) is shown unscaled only.)"
                    % (label(c), "ξ" if kind == "r" else "t*", kind))
                d.w()
            d.plot("fig5-%s-G2%s" % (pre, kind), TERM + "set multiplot layout 1,2 title '%s'\n"
                   "set xlabel '%s'\nset ylabel 'G2'\nset key top right\nplot %s\n"
                   "set xlabel '%s'\n%s\nunset multiplot\n" % (
                       label(c), xl, plots, "r/xi" if kind == "r" else "t/t*",
                       "plot " + plots1 if plots1 else ""),
                   [raw, scl])


def section_scaling(d, flows, groups):
    d.w("## The scaling relations")
    d.w()
    d.w("Paper: z = (β − 1)/ν ≈ %g, and t* ~ ξ^(βη/ν) ~ ξ^%g in SS; "
        "ν = 1/(d − d_f) gives d_f ≈ %g for SS. Ours from the weighted "
        "exponents above, errors propagated to first order (independent "
        "errors assumed)." % (PAPER["z"], PAPER["tstar_xi"], PAPER["df_ss"]))
    d.w()
    d.w("| driving | β | ν | η | z = (β − 1)/ν | βη/ν | d_f = 2 − 1/ν |")
    d.w("|---|---|---|---|---|---|---|")
    for stage in (SS, SRF):
        cs = [c for c in flows if c["stage"] == stage]
        if not cs or stage not in groups:
            continue
        b, eb = groups[stage]
        nu, enu = wmean([c["nu"] for c in cs])[:2]
        eta, eeta = wmean([c["eta"] for c in cs])[:2]
        z = (b - 1) / nu if fin(nu) and nu != 0 else float("nan")
        ez = math.hypot(eb / nu, (b - 1) * enu / nu ** 2) if fin(z) else float("nan")
        q = b * eta / nu if fin(z) else float("nan")
        eq = abs(q) * math.sqrt((eb / b) ** 2 + (eeta / eta) ** 2 + (enu / nu) ** 2) \
            if fin(q) and eta else float("nan")
        df = 2 - 1 / nu if fin(z) else float("nan")
        edf = enu / nu ** 2 if fin(z) else float("nan")
        tail = (" (paper %g: %s) | %s (paper %g: %s) | %s (paper %g: %s) |" % (
            PAPER["z"], verdict(z, ez, PAPER["z"]), pm(q, eq), PAPER["tstar_xi"],
            verdict(q, eq, PAPER["tstar_xi"]), pm(df, edf), PAPER["df_ss"],
            verdict(df, edf, PAPER["df_ss"]))) if stage == SS else \
            " | %s | %s |" % (pm(q, eq), pm(df, edf))
        d.w("| %s | %s | %s | %s | %s%s" % ("SS" if stage == SS else "SRF-CPV",
                                            pm(b, eb), pm(nu, enu), pm(eta, eeta), pm(z, ez), tail))
    d.w()


def section_supplement(d, fcn):
    d.w("## Supplement")
    d.w()
    d.w("### f_c(N)")
    d.w()
    d.w("Paper (φ = 0.925, harmonic): f_c(N) converges to f_c^∞ = %g p0 r0 "
        "with f_c(N) − f_c^∞ ~ N^−%g. Ours: fc-sweep over packings at each "
        "N, the fit f_c(N) = f_inf + a N^−b with the bootstrap over seeds "
        "(docs/ensemble.md)." % (PAPER["fcinf_p0"], PAPER["fcn_b"]))
    d.w()
    if not fcn:
        d.w("No f_c(N) run in this profile.")
        d.w()
        return
    d.w("| N | packings | converged | f_c [ε/r0] | f_c/(p0 r0) |")
    d.w("|---|---|---|---|---|")
    pts = []
    for i, n in enumerate(fcn["n"]):
        d.w("| %d | %d | %d | %s | %s |" % (n, fcn["packings"][i], fcn["converged"][i],
                                            pm(fcn["fc"][i], fcn["fc_se"][i]),
                                            pm(fcn["fc_over_p0"][i], fcn["fc_over_p0_se"][i])))
        pts.append((n, fcn["fc"][i], fcn["fc_se"][i]))
    d.w()
    fit = fcn["fit"]
    if "fcn_f_inf" in fit:
        p0 = mean_se(fcn["p0"])[0]
        finf = num(fit["fcn_f_inf"])
        e = num(fit.get("fcn_f_inf_boot", "nan"))
        e = e if fin(e) else num(fit.get("fcn_f_inf_cov", "nan"))
        b, eb = num(fit["fcn_b"]), num(fit.get("fcn_b_boot", "nan"))
        eb = eb if fin(eb) else num(fit.get("fcn_b_cov", "nan"))
        d.w("f_inf = %s ε/r0 = %s p0 r0 (p0 = %s, the mean over sizes): %s; "
            "b = %s: %s." % (pm(finf, e), pm(finf / p0, e / p0), g(p0),
                             verdict(finf / p0, e / p0, PAPER["fcinf_p0"]),
                             pm(b, eb), verdict(b, eb, PAPER["fcn_b"])))
    else:
        d.w("No f_c(N) fit: %s. Verdict: not measured." % (
            " ".join(fit.get("fcn", "no fit.txt").split()) or "no fit"))
    d.w()
    d.plot("figS-fc-n", TERM + "set logscale x\nset xlabel 'N'\nset ylabel 'f_c [eps/r0]'\n"
           "plot '@D0@' u 1:2:3 w yerrorlines pt 7 t 'f_c, mean over seeds'\n", [[pts]])


def section_supplement2(d, flows, fstars, revs):
    fs = [c for c in fstars if "skip" not in c]
    c = ([x for x in fs if x["phi"] == 0.925] or fs or [None])[0]
    d.w("### CPV against CSF")
    d.w()
    d.w("Paper: γ̇^R against f from SRF-CPV and SRF-CSF fall on one curve "
        "where CSF does not stagnate (N = 16384, φ = 0.925, harmonic).")
    d.w()
    cpv = [x for x in flows if x["stage"] == SRF and x["pot"] == "harmonic"
           and c is not None and x["phi"] == c["phi"]]
    if c is None or not cpv:
        d.w("Not measured: this profile has no SRF-CSF and SRF-CPV runs at one φ.")
        d.w()
    else:
        x = cpv[0]
        csf = [(c["f"][i], c["gR"][i], c["gR_se"][i]) for i in range(len(c["f"]))]
        cp = [(x["s"][i], x["rate"][i], x["rate_se"][i]) for i in range(len(x["s"]))]
        # Where the f ranges overlap: CPV's gdot_R interpolated (log) at CSF's f.
        cps = sorted(cp)
        diffs = []
        for f, gr, ge in csf:
            for (f0, g0, e0), (f1, g1, e1) in zip(cps, cps[1:]):
                if f0 <= f <= f1 and g0 > 0 and g1 > 0 and gr > 0:
                    t = (f - f0) / (f1 - f0) if f1 > f0 else 0
                    gi = math.exp(math.log(g0) + t * (math.log(g1) - math.log(g0)))
                    ei = max(e0, e1)
                    diffs.append((f, gr, gi, math.hypot(ge, ei)))
        d.w("CSF at N = %d, CPV at N = %d (φ = %g). Where the f ranges "
            "overlap (CPV's γ̇^R interpolated in log at CSF's f): %s." % (
                c["n"], x["n"], c["phi"],
                "; ".join("f = %s: CSF %s, CPV %s, %s" % (
                    g(f), g(gr), g(gi), "%.1f standard errors apart" % (abs(gr - gi) / e)
                    if fin(e) and e > 0 else "no error") for f, gr, gi, e in diffs)
                or "none: the two f ranges do not overlap"))
        if c["n"] != x["n"]:
            d.w("The two sizes differ in this profile, so a finite-size "
                "difference is not a difference of the algorithms.")
        d.w()
        d.plot("figS-cpv-csf", TERM + "set logscale y\nset xlabel 'f [eps/r0]'\n"
               "set ylabel 'gdot_R [1/t0]'\nset key top left\n"
               "plot '@D0@' u 1:2:3 w yerrorbars pt 7 t 'SRF-CSF', "
               "'@D1@' u 1:2:3 w yerrorlines pt 5 t 'SRF-CPV'\n",
               [[[p_ for p_ in csf if p_[1] > 0]], [[p_ for p_ in cp if p_[1] > 0]]])
    d.w("### p(t) and A_eff around f*")
    d.w()
    d.w("Paper (N = 16384, φ = 0.925, harmonic): at (f − f_c)/(p0 r0) = 0.02 "
        "the pressure stays flat (a homogeneous liquid), at 0.07 it rises in "
        "some packings, at 0.18 in all; the mean p and A_eff against "
        "(f − f_c)/(p0 r0).")
    d.w()
    if c is None or not c["runs"]:
        d.w("Not measured: no SRF-CSF runs in this profile.")
        d.w()
    else:
        aeff = per_f(c["runs"], "aeff")
        sep = {round(f, 12): m for f, m, _, _ in c["sep"]}
        d.w("| f [ε/r0] | (f − f_c)/(p0 r0) | packings | mean p/p0 | separated (p/p0 > 1.05) | A_eff/L² |")
        d.w("|---|---|---|---|---|---|")
        for i, f in enumerate(c["f"]):
            a_ = [x_ for x_ in aeff if abs(x_[0] - f) <= 1e-9 * f]
            sp = [m for ff, m in sep.items() if abs(ff - f) <= 1e-9 * f]
            d.w("| %s | %s | %d | %s | %s | %s |" % (
                g(f, 4), g((f - c["fc"]) / c["p0"]), c["packings"],
                pm(c["pp0"][i], c["pp0_se"][i]), "%.0f %%" % (100 * sp[0]) if sp else "n/a",
                pm(a_[0][1], a_[0][2]) if a_ else "n/a"))
        d.w()
        xs = [(f - c["fc"]) / c["p0"] for f in c["f"]]
        chosen = []
        for target in (0.02, 0.07, 0.18):
            i = min(range(len(xs)), key=lambda k: abs(xs[k] - target))
            if i not in chosen:
                chosen.append(i)
        blocks, names = [], []
        for i in chosen:
            r = "rate-%s" % [m[1][5:] for m in c["members"]
                             if abs(num(m[1][5:]) - c["f"][i]) <= 1e-9 * c["f"][i]][0]
            for sd, rr in c["members"]:
                if rr != r:
                    continue
                head, rows = read_csv(os.path.join(sd, rr, "series.csv"))
                blocks.append(list(zip(column(head, rows, "t"), column(head, rows, "p_over_p0"))))
                names.append("(f-f_c)/p0 = %s, %s" % (g(xs[i], 2), os.path.basename(sd)))
        if blocks:
            d.plot("figS-pt", TERM + "set xlabel 't [t0]'\nset ylabel 'p/p0'\n"
                   "set key top left\nplot " + clauses("@D0@", blocks, names, "l") + "\n",
                   [blocks])
        d.plot("figS-aeff", TERM + "set xlabel '(f - f_c)/(p0 r0)'\nset ylabel 'A_eff/L^2, p/p0'\n"
               "set key bottom left\nplot '@D0@' u 1:2:3 w yerrorlines pt 7 t 'A_eff/L^2', "
               "'@D1@' u 1:2:3 w yerrorlines pt 5 t 'mean p/p0'\n",
               [[[((f - c["fc"]) / c["p0"], m, se) for f, m, se, _ in aeff]],
                [[(xs[i], c["pp0"][i], c["pp0_se"][i]) for i in range(len(xs))]]])
    d.w("### Shear-reversal t* against γ̇")
    d.w()
    d.w("Paper (N = 65536, both potentials): t* = t_f − t_i after γ̇ → −γ̇ "
        "scales as γ̇^−0.93. Ours: `softdisk run` with reverse_every "
        "(docs/reversal.md) per seed and rate; t* the mean over each run's "
        "reversals, then over seeds.")
    d.w()
    if not revs:
        d.w("Not measured in this profile.")
        d.w()
        return
    d.w("| potential | N | γ̇ [1/t0] | seeds | t* [t0] |")
    d.w("|---|---|---|---|---|")
    blocks = []
    for r in revs:
        for rate, m, se, k in r["rows"]:
            d.w("| %s | %d | %s | %d | %s |" % (r["pot"], r["n"], g(rate), k, pm(m, se)))
        blocks.append([(rate, m, se) for rate, m, se, _ in r["rows"] if fin(m) and m > 0])
    d.w()
    for r, b_ in zip(revs, blocks):
        fit = d.powfit(b_)
        if fit:
            d.w("%s: t* ~ γ̇^b with b = %s, χ²/dof = %s/%d; against −0.93: %s." % (
                r["pot"], pm(fit["b"], fit["err"]), g(fit["chi2"]), fit["dof"],
                verdict(fit["b"], fit["err"], -0.93)))
        else:
            d.w("%s: no power-law fit (fewer than 3 rates with a t* and an error)." % r["pot"])
        if r["failed"]:
            d.w("(%d runs of %s have no summary.txt.)" % (r["failed"], r["pot"]))
    d.w()
    d.plot("figS-reversal", TERM + "set logscale xy\nset xlabel 'gdot [1/t0]'\n"
           "set ylabel 't* [t0]'\nplot " + clauses("@D0@", blocks, [r["pot"] for r in revs],
                                                   "yerrorlines") + "\n", [blocks])


def section_checks(d, flows):
    d.w("## What was checked, and where we may differ")
    d.w()
    d.w("Per configuration: the averaging window (run length less the "
        "transient) over the longest t* of its rates; the box over the "
        "largest ξ; the rate window; members that failed.")
    d.w()
    d.w("| configuration | packings | window / t* (smallest) | L / ξ (smallest) | rates | decades | failed members |")
    d.w("|---|---|---|---|---|---|---|")
    for c in flows:
        with open(os.path.join(os.path.dirname(c["dir"]), c["name"] + ".ini")) as fp:
            keys = dict(ln.split(" = ", 1) for ln in fp.read().splitlines()
                        if " = " in ln and not ln.startswith("#"))
        length = num(keys.get("strain" if c["stage"] == SS else "travel", "nan"))
        trans = num(keys.get("transient", "0"))
        ctl = c["rate"] if c["stage"] == SS else c["ctl"]
        ratios = []
        for p in lengths_of(c):
            if fin(p[4]) and p[4] > 0:
                ratios.append((length - trans) / p[6] / p[4])
        dec = math.log10(max(ctl) / min(ctl)) if ctl and min(ctl) > 0 else float("nan")
        d.w("| %s | %d | %s | %s | %d | %s | %d |" % (
            label(c), c["packings"], g(min(ratios)) if ratios else "n/a",
            g(c["L"] / c["xi_max"]) if fin(c.get("xi_max")) else "n/a",
            len(ctl), g(dec, 2), c["failed"]))
    d.w()
    d.w("The time step is that of docs/performance.md (Euler at Δt = 0.85 t0, "
        "4e-4 relative in the mean stress). σ_c and f_c are the fitted "
        "thresholds of the Herschel-Bulkley law; a negative one is flagged "
        "in the tables' warnings and means the rates do not pin it. The "
        "paper's force scale for f/p0 is not pinned down (docs/physics.md "
        "§9.8): f is reported in ε/r0 and as f/(p0 r0) with p0 the packing's "
        "pressure, and a mismatch of scale is a finding, not a fit parameter.")
    d.w()


def write(a, plan):
    d = Doc(a)
    runs = []
    rp = os.path.join(a.out, "run.txt")
    if not os.path.exists(rp):
        die("no %s: run `tools/reproduce_paper.py run --profile %s` first" % (rp, a.profile))
    begun = 0
    with open(rp) as fp:
        for line in fp:
            w = line.split()
            if w[:1] == ["begin"]:
                begun += 1
            elif w[:1] == ["invocation"]:
                runs.append(dict(zip(w[1::2], w[2::2])))
    d.interrupted = begun - len(runs)
    flows, sweeps, fstars, revs, fcn = [], [], [], [], None
    for cfg in plan:
        stage, kind, name, phi, pot = (cfg["stage"], cfg["kind"], cfg["name"],
                                       cfg["phi"], cfg["pot"])
        if kind == "flow":
            c = load_flow(d, stage, name, phi, pot)
            if c is None:
                die("%s/%s/%s: no ensemble.csv (is the run finished?)" % (a.out, stage, name))
            flows.append(c)
        elif kind == "fstar":
            fstars.append(load_fstar(d, cfg, plan))
        elif kind == "runs":
            revs.append(load_reversal(d, cfg))
        elif stage == "fc-phi":
            s = load_sweep(d, stage, name, phi)
            if s is None:
                die("%s/%s/%s: no ensemble.csv" % (a.out, stage, name))
            sweeps.append(s)
        else:
            fcn = load_sweep(d, stage, name, phi)
    section_header(d, runs)
    section_fig1(d, sweeps, flows, fstars)
    section_fig2(d, fstars)
    groups = section_fig3(d, flows)
    section_fig4(d, flows)
    section_fig5(d, flows)
    section_scaling(d, flows, groups)
    section_supplement(d, fcn)
    section_supplement2(d, flows, fstars, revs)
    section_checks(d, flows)
    tmp = a.doc + ".tmp"
    with open(tmp, "w") as fp:
        fp.write("\n".join(d.text).rstrip("\n") + "\n")
    os.replace(tmp, a.doc)
    shutil.rmtree(d.tmp, ignore_errors=True)
    sys.stderr.write("paper_doc: wrote %s and %d plots in %s\n" % (a.doc, len(d.pngs), d.docdir))


def load_fstar(d, cfg, plan):
    """The SRF-CSF ensemble above f_c and its softdisk mips."""
    from reproduce_paper import fc_of, packings
    dirp = os.path.join(d.out, cfg["stage"], cfg["name"])
    c = {"phi": cfg["phi"], "pot": cfg["pot"], "dir": dirp, "cfg": cfg}
    if os.path.exists(dirp + ".skip"):
        with open(dirp + ".skip") as fp:
            c["skip"] = fp.read().strip()
        return c
    c["fc"], c["p0"] = fc_of(d.out, plan, cfg)
    head, rows = read_csv(os.path.join(dirp, "ensemble.csv"))
    if not rows:
        die("%s: no ensemble.csv (is the run finished?)" % dirp)
    c["n"] = int(column(head, rows, "n")[0])
    c["packings"] = int(max(column(head, rows, "packings")))
    c["f"] = column(head, rows, "f")
    c["gR"], c["gR_se"] = column(head, rows, "gdot_R"), column(head, rows, "gdot_R_se")
    c["pp0"], c["pp0_se"] = column(head, rows, "p_over_p0"), column(head, rows, "p_over_p0_se")
    c["runs"], c["lines"] = [], {}
    mp = os.path.join(dirp, "mips.txt")
    if os.path.exists(mp):
        with open(mp) as fp:
            for line in fp:
                w = line.split()
                if not w or line.startswith("#"):
                    continue
                if len(w) == 14 and os.path.sep in w[0]:
                    # mips names each run as the pipeline gave it (relative
                    # to where it ran): found again under this folder.
                    tag = "/%s/" % cfg["name"]
                    rel = w[0].split(tag, 1)[1] if tag in w[0] else w[0]
                    c["runs"].append({"dir": os.path.join(dirp, rel), "f": num(w[1]),
                                      "state": w[5],
                                      "fast": num(w[8]), "maxpp0": num(w[9]),
                                      "sep": w[10] == "1", "aeff": num(w[11])})
                else:
                    c["lines"][w[0]] = " ".join(w[1:])
    c["members"] = [(sd, r) for _, _, sd in packings(dirp) for r in sorted(os.listdir(sd))
                    if r.startswith("rate-")]
    return c


def per_f(runs, key, fn=None):
    """[(f, mean, se, count)] of a run quantity grouped by the rate folder."""
    groups = {}
    for r in runs:
        groups.setdefault(os.path.basename(r["dir"]), []).append(r)
    out = []
    for g_ in groups.values():
        vals = [fn(r) if fn else r[key] for r in g_]
        m, se, n = mean_se(vals)
        out.append((sum(r["f"] for r in g_) / len(g_), m, se, n))
    return sorted(out)


def crossing(pts, level=0.5):
    """The first x where y rises through level, linear between points;
    with the bracketing xs. (nan, lo, hi) when it does not cross."""
    for (x0, y0), (x1, y1) in zip(pts, pts[1:]):
        if y0 < level <= y1:
            return x0 + (level - y0) * (x1 - x0) / (y1 - y0), x0, x1
    return float("nan"), float("nan"), float("nan")


def fstar_numbers(c):
    """f* by the equal-probability rule (mips) and by the pressure rule."""
    fs = c["lines"].get("f_star", "none")
    w = fs.split()
    c["fstar_v"] = num(w[0]) if w and w[0] != "none" else float("nan")
    c["fstar_note"] = fs
    if not fin(c["fstar_v"]):
        why = c["lines"].get("speed_threshold", "")
        c["fstar_note"] = "none (%s" % why.split("(", 1)[1] if "(" in why else "none"
    # The bracket: the two self-forces between which the mean fast weight
    # over the packings crosses 1/2 (the runs at one f grouped).
    flow = [(f, m) for f, m, _, k in per_f(c["runs"], "fast") if k > 0]
    _, lo, hi = crossing(flow)
    c["fstar_v_br"] = (lo, hi)
    sep = per_f(c["runs"], None, lambda r: 1.0 if r["sep"] else 0.0)
    c["sep"] = sep
    c["fstar_p"], plo, phi_ = crossing([(f, m) for f, m, _, _ in sep])
    c["fstar_p_br"] = (plo, phi_)
    if not sep:
        c["fstar_p_note"] = "no runs"
    elif all(m >= 0.5 for _, m, _, _ in sep):
        c["fstar_p_note"] = "below the smallest f (%s): every f separates" % g(sep[0][0])
    elif all(m < 0.5 for _, m, _, _ in sep):
        c["fstar_p_note"] = "above the largest f (%s): no f separates in half the packings" % g(sep[-1][0])
    else:
        c["fstar_p_note"] = ""


def load_reversal(d, cfg):
    dirp = os.path.join(d.out, cfg["stage"], cfg["name"])
    from reproduce_paper import expand_seeds
    n = cfg["keys"]["n"]
    c = {"pot": cfg["pot"], "phi": cfg["phi"], "n": int(n), "rows": [], "failed": 0}
    for rate in cfg["pipe"]["rates"].split(","):
        ts = []
        for seed in expand_seeds(cfg["pipe"]["seeds"]):
            sp = os.path.join(dirp, "n-%s" % n, "seed-%d" % seed, "rate-%s" % rate,
                              "summary.txt")
            if not os.path.exists(sp):
                c["failed"] += 1
                continue
            with open(sp) as fp:
                for line in fp:
                    w = line.split()
                    if w[:1] == ["t_star[t0]"]:
                        ts.append(num(w[1]))
        m, se, k = mean_se(ts)
        c["rows"].append((num(rate), m, se, k))
    return c
