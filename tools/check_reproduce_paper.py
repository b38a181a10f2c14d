#!/usr/bin/env python3
"""make check-paper: the arithmetic and the refusals of the reproduce-paper
pipeline (tools/reproduce_paper.py, tools/paper_doc.py) against
independent answers, and, given the folder of a finished run
(--doc FILE), that its document has every section with a plot.

Each check prints one line; the last line is "N passed, N failed".
"""
import math
import os
import re
import subprocess
import sys
import tempfile

HERE = os.path.dirname(os.path.abspath(__file__))
sys.path.insert(0, HERE)
import paper_doc  # noqa: E402
import reproduce_paper  # noqa: E402

passed = failed = 0


def check(name, ok, detail=""):
    global passed, failed
    if ok:
        passed += 1
        print("ok   %s" % name)
    else:
        failed += 1
        print("FAIL %s %s" % (name, detail))


def close(a, b, rel):
    return abs(a - b) <= rel * abs(b)


# chi2 survival against closed forms: k = 2 gives exp(-x/2); k = 1 gives
# erfc(sqrt(x/2)); k = 4 gives exp(-x/2) (1 + x/2).
for x in (0.1, 1.0, 3.0, 10.0, 40.0):
    check("chi2_sf k=2 x=%g" % x, close(paper_doc.chi2_sf(x, 2), math.exp(-x / 2), 1e-12))
    check("chi2_sf k=1 x=%g" % x, close(paper_doc.chi2_sf(x, 1), math.erfc(math.sqrt(x / 2)), 1e-9))
    check("chi2_sf k=4 x=%g" % x,
          close(paper_doc.chi2_sf(x, 4), math.exp(-x / 2) * (1 + x / 2), 1e-9))

# Weighted mean of two values with errors 1 and 2: (4a + b)/5, error
# sqrt(4/5), chi2 = (a - b)^2/5.
m, e, chi2, dof, p = paper_doc.wmean([(1.0, 1.0), (3.0, 2.0)])
check("wmean mean", close(m, 1.4, 1e-14), m)
check("wmean error", close(e, math.sqrt(0.8), 1e-14), e)
check("wmean chi2", close(chi2, 0.8, 1e-14) and dof == 1, (chi2, dof))

# A plateau G_inf = 0.3 under an exponential of time 50: (G - G_inf) /
# (1 - G_inf) = exp(-t/50) crosses 1/e at t = 50; the grid's linear
# interpolation is within 1 % at a spacing of 2.
curve = [(t, 0.3 + 0.7 * math.exp(-t / 50.0), 1e-3) for t in range(0, 2000, 2)]
t, te, ginf = paper_doc.tstar_rel(curve)
check("tstar_rel plateau", abs(ginf - 0.3) < 1e-9, ginf)
check("tstar_rel t*", abs(t - 50.0) < 0.5, t)
check("tstar_rel error", close(te, 1e-3 / (0.7 * math.exp(-1) / 50), 0.05), te)
check("tstar_rel no crossing",
      math.isnan(paper_doc.tstar_rel([(t, 0.9, 0.0) for t in range(20)])[0]))

# The first rise through 1/2, linear between points.
x, lo, hi = paper_doc.crossing([(1, 0.0), (2, 0.25), (3, 0.75), (4, 1.0)])
check("crossing", x == 2.5 and (lo, hi) == (2, 3), (x, lo, hi))
check("crossing none", math.isnan(paper_doc.crossing([(1, 0.6), (2, 0.9)])[0]))

# Verdicts: more than 2 errors apart differs, whatever the error; within
# 2 agrees, unless the error is over half the paper's value (not
# resolved); no error is not resolved.
check("verdict agrees", paper_doc.verdict(2.45, 0.1, 2.3).startswith("agrees (1.5"))
check("verdict differs", paper_doc.verdict(2.6, 0.1, 2.3).startswith("differs by 3.0"))
check("verdict wide", paper_doc.verdict(2.6, 2.0, 2.3).startswith("not resolved"))
check("verdict none", paper_doc.verdict(2.6, float("nan"), 2.3).startswith("not resolved"))
check("verdict wide but far", paper_doc.verdict(0.495, 0.075, 0.137).startswith("differs by 4.8"))

# f = f_c + x p0 to 4 digits; seeds of a range list.
check("fstar_rates", reproduce_paper.fstar_rates(0.002, 0.0075, "0.02,0.1")
      == "0.00215,0.00275")
check("expand_seeds", reproduce_paper.expand_seeds("1:3,7") == [1, 2, 3, 7])

# A profile that changes a physical key, names an unknown stage or a key
# its figure file does not set is refused, with its file and line.
for body, want in (("ss.phi = 0.8\n", "may not change 'phi'"),
                   ("ss.n = 64\nnope.n = 64\n", ":2: unknown stage 'nope'"),
                   ("fc-phi.strain = 2\n", "'strain' is not a key of fc-phi"),
                   ("ss.n = 64\nss.n = 128\n", ":2: ss.n is given twice")):
    path = os.path.join(reproduce_paper.PAPER_DIR, "profile-check-tmp.ini")
    with open(path, "w") as fp:
        fp.write(body)
    try:
        r = subprocess.run([sys.executable, os.path.join(HERE, "reproduce_paper.py"),
                            "dry", "--profile", "check-tmp", "--bin", "/bin/true"],
                           capture_output=True, text=True)
    finally:
        os.remove(path)
    check("profile refused: %s" % want, r.returncode == 1 and want in r.stderr
          and "profile-check-tmp.ini" in r.stderr, r.stderr.strip())

# Every shipped profile parses and keeps every stage's physics: the
# configurations differ from the paper profile's only in PROFILE_KEYS.
paper = reproduce_paper.configs("paper")
for prof in ("ci", "local"):
    cs = reproduce_paper.configs(prof)
    same = len(cs) == len(paper)
    for a, b in zip(cs, paper):
        ka = {k: v for k, v in a["keys"].items() if k not in reproduce_paper.PROFILE_KEYS}
        kb = {k: v for k, v in b["keys"].items() if k not in reproduce_paper.PROFILE_KEYS}
        pa = {k: v for k, v in a["pipe"].items() if k not in reproduce_paper.PROFILE_KEYS}
        pb = {k: v for k, v in b["pipe"].items() if k not in reproduce_paper.PROFILE_KEYS}
        same = same and ka == kb and pa == pb and a["name"] == b["name"]
    check("profile %s changes only sizes, seeds and run lengths" % prof, same)

# A finished document: every section, and every image it links exists.
if len(sys.argv) == 3 and sys.argv[1] == "--doc":
    doc = sys.argv[2]
    with open(doc) as fp:
        text = fp.read()
    for sec in ("## Fig. 1", "## Fig. 2", "## Fig. 3", "## Fig. 4", "## Fig. 5",
                "## The scaling relations", "### f_c(N)", "### CPV against CSF",
                "### p(t) and A_eff", "### Shear-reversal", "## What was checked"):
        check("document has %s" % sec, sec in text)
    imgs = [ln.split("](", 1)[1].split(")", 1)[0] for ln in text.splitlines()
            if "![" in ln]
    base = os.path.dirname(os.path.abspath(doc))
    check("document links %d images, all present" % len(imgs), len(imgs) >= 15 and
          all(os.path.exists(os.path.join(base, i)) for i in imgs),
          [i for i in imgs if not os.path.exists(os.path.join(base, i))])
    check("document has no unformatted value (nan, inf)",
          not re.search(r"\b-?(nan|inf)\b", text), re.findall(r".{30}\bnan\b.{10}", text)[:3])

print("%d passed, %d failed" % (passed, failed))
sys.exit(1 if failed else 0)
