#!/usr/bin/env python3
"""The body of `make reproduce-paper PROFILE=...` (docs/paper.md): the
paper's figures from ensembles over packings.

    tools/reproduce_paper.py run   --profile P [--out DIR] [--jobs J]
    tools/reproduce_paper.py dry   --profile P [--ranks K]
    tools/reproduce_paper.py doc   --profile P [--out DIR] [--doc FILE]

Every figure has one parameter file under docs/paper/ (fig*.ini): the
keys of `softdisk ensemble` plus two of this pipeline, `phis` and
`potentials`, which make one ensemble per (phi, potential). A profile,
docs/paper/profile-P.ini, changes only the sizes, seeds and run lengths
of these files (PROFILE_KEYS), as lines `STAGE.KEY = VALUE`; any other key
is refused with its file and line before anything runs.

`run` makes (or resumes) every ensemble into OUT/STAGE/CONFIG/ with
`softdisk ensemble`, then `softdisk modulus` of every packing of the flow
stages (G0 and V_s for the collapse), and removes the velocity
snapshots once their correlations are written (KEEP_SNAPSHOTS=1 keeps
them). `dry` prints each ensemble's member count and core-hours from
`softdisk ensemble --dry-run` and their totals, and runs nothing. `doc`
writes DOC (default docs/paper.md) and its plots (DOCDIR, default
docs/paper/) from the run folders: every number is read from them, none
typed in, except the paper's own values (PAPER), which are quoted.

Python standard library only; gnuplot draws; power laws are fitted by
tools/powfit (sd_fit_pow of the library, docs/fit.md).
"""
import argparse
import concurrent.futures
import math
import os
import shlex
import shutil
import subprocess
import sys
import time

HERE = os.path.dirname(os.path.abspath(__file__))
ROOT = os.path.dirname(HERE)
PAPER_DIR = os.path.join(ROOT, "docs", "paper")

# (stage, figure file, kind): flow = a flow curve per configuration
# (softdisk ensemble), sweep = fc-sweep members, fstar = SRF-CSF
# ensembles at f = f_c + x p0 r0 (f_c, p0 of stage fc-phi) measured by
# softdisk mips, runs = one softdisk run per seed and rate. In this order
# they run and are written up.
STAGES = [
    ("fc-phi", "fig1-fc-phi.ini", "sweep"),
    ("fstar", "fig2-fstar.ini", "fstar"),
    ("ss", "fig3-ss.ini", "flow"),
    ("srf-cpv", "fig3-srf-cpv.ini", "flow"),
    ("fc-n", "figS-fc-n.ini", "sweep"),
    ("reversal", "figS-reversal.ini", "runs"),
]
# Keys of the pipeline, taken out of the figure files: one configuration
# per (phi, potential); offsets of fstar; rates and seeds of runs.
PIPELINE_KEYS = {"sweep": ("phis", "potentials"), "flow": ("phis", "potentials"),
                 "fstar": ("phis", "potentials", "offsets"),
                 "runs": ("phis", "potentials", "rates", "seeds")}
PROFILE_KEYS = ("n", "ns", "seeds", "steps", "strain", "travel", "time",
                "time_max", "transient", "snapshot_spacing",
                "checkpoint_every")


def die(msg):
    sys.stderr.write("reproduce-paper: %s\n" % msg)
    sys.exit(1)


def say(msg):
    sys.stderr.write("reproduce-paper: %s\n" % msg)
    sys.stderr.flush()


def read_ini(path):
    """[(key, value, line number)] of a softdisk parameter file."""
    out = []
    try:
        fp = open(path)
    except OSError as e:
        die("cannot read %s: %s" % (path, e.strerror))
    with fp:
        for no, line in enumerate(fp, 1):
            line = line.split("#", 1)[0].strip()
            if not line:
                continue
            if "=" not in line:
                die("%s:%d: not 'key = value': %s" % (path, no, line))
            k, v = (w.strip() for w in line.split("=", 1))
            out.append((k, v, no))
    return out


def read_profile(name):
    """{stage: {key: value}} of docs/paper/profile-NAME.ini, checked."""
    path = os.path.join(PAPER_DIR, "profile-%s.ini" % name)
    if not os.path.exists(path):
        have = sorted(f[8:-4] for f in os.listdir(PAPER_DIR)
                      if f.startswith("profile-") and f.endswith(".ini"))
        die("PROFILE=%s: no %s (profiles: %s)" % (name, path, ", ".join(have)))
    figs = {s: dict((k, v) for k, v, _ in read_ini(os.path.join(PAPER_DIR, f)))
            for s, f, _ in STAGES}
    prof = {s: {} for s, _, _ in STAGES}
    for k, v, no in read_ini(path):
        stage, _, key = k.partition(".")
        if stage not in prof:
            die("%s:%d: unknown stage '%s' (stages: %s)"
                % (path, no, stage, ", ".join(prof)))
        if key not in PROFILE_KEYS:
            die("%s:%d: a profile may not change '%s' (only the sizes, seeds "
                "and run lengths: %s)" % (path, no, key, ", ".join(PROFILE_KEYS)))
        if key not in figs[stage]:
            die("%s:%d: '%s' is not a key of %s's figure file, so a profile "
                "cannot change it" % (path, no, key, stage))
        if key in prof[stage]:
            die("%s:%d: %s.%s is given twice" % (path, no, stage, key))
        prof[stage][key] = v
    return prof


def configs(profile):
    """The plan: one dict per configuration, in the order of STAGES, with
    stage, kind, name, phi, potential, keys (the softdisk keys) and pipe
    (the pipeline keys, after the profile's changes)."""
    prof = read_profile(profile)
    out = []
    for stage, fname, kind in STAGES:
        keys = dict((k, v) for k, v, _ in read_ini(os.path.join(PAPER_DIR, fname)))
        keys.update(prof[stage])
        pipe = {}
        for k in PIPELINE_KEYS[kind]:
            if k not in keys:
                die("%s: no '%s'" % (fname, k))
            pipe[k] = keys.pop(k)
        for phi in pipe["phis"].split(","):
            for pot in pipe["potentials"].split(","):
                k = dict(keys)
                k["phi"] = phi
                k["potential"] = pot
                out.append({"stage": stage, "kind": kind,
                            "name": "phi-%s-%s" % (phi, pot), "phi": float(phi),
                            "pot": pot, "keys": k, "pipe": pipe})
    return out


def fc_of(out, plan, cfg):
    """(f_c, p0) of the fc-phi configuration at cfg's phi and potential:
    the means over packings of its ensemble.csv (nan if not there)."""
    src = [c for c in plan if c["stage"] == "fc-phi" and c["phi"] == cfg["phi"]
           and c["pot"] == cfg["pot"]]
    if not src:
        die("fstar %s: no fc-phi configuration at phi = %g, %s (the two "
            "figure files must list the same phis)" % (cfg["name"], cfg["phi"], cfg["pot"]))
    path = os.path.join(out, "fc-phi", src[0]["name"], "ensemble.csv")
    nan = float("nan")
    if not os.path.exists(path):
        return nan, nan
    with open(path) as fp:
        rows = [ln.strip().split(",") for ln in fp if not ln.startswith("#")]
    head, row = rows[0], rows[1]
    fc = float(row[head.index("fc[eps/r0]")])
    p0 = float(row[head.index("p0[eps/r0^2]")])
    return fc, p0


def fstar_rates(fc, p0, offsets):
    """The self-forces f = f_c + x p0 of the offsets x, to 4 digits."""
    return ",".join("%.4g" % (fc + float(x) * p0) for x in offsets.split(","))


def write_atomic(path, text):
    tmp = path + ".tmp"
    with open(tmp, "w") as fp:
        fp.write(text)
    os.replace(tmp, path)


def scene_file(out, stage, name, keys, profile):
    """OUT/STAGE/NAME.ini: the ensemble's parameter file."""
    os.makedirs(os.path.join(out, stage), exist_ok=True)
    path = os.path.join(out, stage, name + ".ini")
    text = "# reproduce-paper: stage %s, %s, profile %s\n" % (stage, name, profile)
    text += "".join("%s = %s\n" % kv for kv in keys.items())
    write_atomic(path, text)
    return path


def commit():
    try:
        c = subprocess.run(["git", "-C", ROOT, "rev-parse", "--short", "HEAD"],
                           capture_output=True, text=True).stdout.strip()
        d = subprocess.run(["git", "-C", ROOT, "status", "--porcelain",
                            "--untracked-files=no"],
                           capture_output=True, text=True).stdout.strip()
    except OSError:
        return "unknown"
    return (c or "unknown") + ("-dirty" if d else "")


def packings(dirpath):
    """[(N, seed, seed folder)] under an ensemble folder."""
    out = []
    for nd in sorted(os.listdir(dirpath)):
        if not nd.startswith("n-"):
            continue
        for sd in sorted(os.listdir(os.path.join(dirpath, nd))):
            if sd.startswith("seed-"):
                out.append((int(nd[2:]), int(sd[5:]),
                            os.path.join(dirpath, nd, sd)))
    return out


def run_modulus(binp, seeddir):
    """softdisk modulus of a packing into its modulus.txt, once."""
    pk = os.path.join(seeddir, "packing.xyz")
    out = os.path.join(seeddir, "modulus.txt")
    if os.path.exists(out) or not os.path.exists(pk):
        return
    r = subprocess.run([binp, "modulus", pk], capture_output=True, text=True)
    if r.returncode != 0:
        say("modulus of %s failed (%d): %s" % (pk, r.returncode, r.stderr.strip()))
        return
    write_atomic(out, r.stdout)


def drop_snapshots(dirpath):
    """Remove members' snapshots/ once their corr_t.csv is written."""
    for root, dirs, files in os.walk(dirpath):
        if "snapshots" in dirs and "corr_t.csv" in files:
            shutil.rmtree(os.path.join(root, "snapshots"))
            dirs.remove("snapshots")


def ensemble(a, ini, dest, env):
    """softdisk ensemble INI out=DEST (or under --mpirun, softdisk-mpi),
    its output appended to DEST.log; the exit status."""
    if a.mpirun:
        cmd = shlex.split(a.mpirun) + [a.mpibin, "ensemble", ini, "out=" + dest,
                                       "--quiet"]
    else:
        cmd = [a.bin, "ensemble", ini, "out=" + dest, "--jobs", str(a.jobs),
               "--quiet"]
    with open(dest + ".log", "a") as lf:
        return subprocess.run(cmd, stdout=lf, stderr=subprocess.STDOUT,
                              env=env).returncode


def run_fstar(a, plan, cfg, ini_keys, dest, env):
    """The SRF-CSF ensemble above f_c, then softdisk mips of its members
    into DEST/mips.txt; the ensemble's exit status, or None when f_c is
    not known (DEST.skip says why)."""
    fc, p0 = fc_of(a.out, plan, cfg)
    if not (fc > 0 and p0 > 0):
        write_atomic(dest + ".skip", "no f_c at phi = %g (fc-phi gave f_c = %g, "
                     "p0 = %g): no self-forces to run\n" % (cfg["phi"], fc, p0))
        return None
    ini_keys["rates"] = fstar_rates(fc, p0, cfg["pipe"]["offsets"])
    ini = scene_file(a.out, cfg["stage"], cfg["name"], ini_keys, a.profile)
    rc = ensemble(a, ini, dest, env)
    runs = sorted(os.path.join(sd, r) for _, _, sd in packings(dest)
                  for r in os.listdir(sd) if r.startswith("rate-")
                  and os.path.exists(os.path.join(sd, r, "summary.txt")))
    r = subprocess.run([a.bin, "mips"] + runs, capture_output=True, text=True)
    if r.returncode != 0:
        say("mips of %s failed (%d): %s" % (dest, r.returncode, r.stderr.strip()))
    else:
        write_atomic(os.path.join(dest, "mips.txt"), r.stdout)
    return rc


def run_runs(a, cfg, ini, dest, env):
    """One softdisk run per seed and rate into DEST/n-N/seed-S/rate-R,
    --jobs at a time; a folder with its summary.txt is finished, any other
    resumes from its checkpoint. 1 if a run failed (DEST.failures)."""
    n = cfg["keys"]["n"]
    todo = []
    for seed in expand_seeds(cfg["pipe"]["seeds"]):
        for rate in cfg["pipe"]["rates"].split(","):
            d = os.path.join(dest, "n-%s" % n, "seed-%d" % seed, "rate-%s" % rate)
            if not os.path.exists(os.path.join(d, "summary.txt")):
                todo.append((seed, rate, d))

    def one(job):
        seed, rate, d = job
        os.makedirs(os.path.dirname(d), exist_ok=True)
        with open(d + ".log", "a") as lf:
            return job, subprocess.run([a.bin, "run", ini, "seed=%d" % seed,
                                        "gdot=" + rate, "out=" + d],
                                       stdout=lf, stderr=subprocess.STDOUT,
                                       env=env).returncode
    bad = []
    with concurrent.futures.ThreadPoolExecutor(max_workers=a.jobs) as ex:
        for (seed, rate, d), rc in ex.map(one, todo):
            if rc != 0:
                bad.append("%s exit %d (log %s.log)" % (d, rc, d))
    write_atomic(dest + ".failures", "".join(b + "\n" for b in bad))
    return 1 if bad else 0


def expand_seeds(spec):
    """The seeds of a list like 1:4,7."""
    out = []
    for part in spec.split(","):
        lo, _, hi = part.partition(":")
        out.extend(range(int(lo), int(hi or lo) + 1))
    return out


def cmd_run(a):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    plan = configs(a.profile)
    os.makedirs(a.out, exist_ok=True)
    t_start = time.time()
    failed = []
    # A "begin" line now, the "invocation" line when done: an interrupted
    # invocation is a begin without its end, and the document says so.
    with open(os.path.join(a.out, "run.txt"), "a") as fp:
        fp.write("begin profile %s commit %s start %s\n"
                 % (a.profile, commit(),
                    time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t_start))))
    for i, cfg in enumerate(plan):
        stage, name, kind = cfg["stage"], cfg["name"], cfg["kind"]
        dest = os.path.join(a.out, stage, name)
        keys = dict(cfg["keys"])
        say("[%d/%d] %s %s (log %s.log)" % (i + 1, len(plan), stage, name, dest))
        t0 = time.time()
        if kind == "fstar":
            rc = run_fstar(a, plan, cfg, keys, dest, env)
            if rc is None:
                say("%s %s: skipped, no f_c (%s.skip)" % (stage, name, dest))
                continue
        elif kind == "runs":
            rc = run_runs(a, cfg, scene_file(a.out, stage, name, keys, a.profile),
                          dest, env)
        else:
            rc = ensemble(a, scene_file(a.out, stage, name, keys, a.profile),
                          dest, env)
        wall = time.time() - t0
        with open(dest + ".wall", "a") as wf:
            wf.write("%.1f\n" % wall)
        if rc == 1:
            failed.append("%s/%s" % (stage, name))
            say("%s %s: some members failed (%s)" % (stage, name, dest))
        elif rc != 0:
            die("%s %s: softdisk ensemble exited %d (see %s.log)"
                % (stage, name, rc, dest))
        if kind == "flow":
            for _, _, sd in packings(dest):
                run_modulus(a.bin, sd)
            if os.environ.get("KEEP_SNAPSHOTS", "0") != "1":
                drop_snapshots(dest)
        say("%s %s: %.0f s" % (stage, name, wall))
    with open(os.path.join(a.out, "run.txt"), "a") as fp:
        fp.write("invocation profile %s commit %s start %s end %s wall %.0f jobs %s\n"
                 % (a.profile, commit(),
                    time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime(t_start)),
                    time.strftime("%Y-%m-%dT%H:%M:%SZ", time.gmtime()),
                    time.time() - t_start, a.mpirun or a.jobs))
    if failed:
        say("members failed in: %s (the reductions use the rest)" % ", ".join(failed))


def cmd_dry(a):
    plan = configs(a.profile)
    tmp = os.path.join(a.out, "dry-run")
    os.makedirs(tmp, exist_ok=True)
    tot_m, tot_h, bound = 0, 0.0, False
    print("# reproduce-paper PROFILE=%s: members and cost of every ensemble "
          "(softdisk ensemble --dry-run, speed measured on this machine)" % a.profile)
    print("%-8s %-22s %8s %14s" % ("stage", "config", "members", "core-hours"))
    longest = 0.0
    for cfg in plan:
        keys = dict(cfg["keys"])
        if cfg["kind"] == "fstar":
            # The cost does not depend on f (the run length is a time).
            keys["rates"] = ",".join("%g" % (1e-3 * (1 + i)) for i, _ in
                                     enumerate(cfg["pipe"]["offsets"].split(",")))
        elif cfg["kind"] == "runs":
            # A reversal run costs what the run without reversals does.
            keys.pop("reverse_every", None)
            keys["rates"] = cfg["pipe"]["rates"]
            keys["seeds"] = cfg["pipe"]["seeds"]
        ini = scene_file(tmp, cfg["stage"], cfg["name"], keys, a.profile)
        r = subprocess.run([a.bin, "ensemble", ini,
                            "out=" + os.path.join(tmp, cfg["stage"], cfg["name"]),
                            "--dry-run", "--ranks", str(a.ranks)],
                           capture_output=True, text=True,
                           env=dict(os.environ, OMP_NUM_THREADS="1"))
        if r.returncode != 0:
            die("%s %s: softdisk ensemble --dry-run exited %d: %s"
                % (cfg["stage"], cfg["name"], r.returncode, r.stderr.strip()))
        members, hours, lower = 0, float("nan"), False
        for line in r.stdout.splitlines():
            w = line.split()
            if w and w[0] == "member":
                members += 1
                longest = max(longest, float(w[-1]) / 3600.0)
            elif w[:1] == ["total"]:
                hours = float(w[1])
                lower = "lower bound" in line
        tot_m += members
        tot_h += hours
        bound = bound or lower
        print("%-8s %-22s %8d %14.4g%s" % (cfg["stage"], cfg["name"], members, hours,
                                           " (lower bound)" if lower else ""))
    print("total %d members, %.4g core-hours%s; wall on %d processes or ranks "
          "at least %.3g hours (the larger of total/K and the longest member)"
          % (tot_m, tot_h, " (a lower bound: fc-sweep members make an unknown "
             "number of relaxations)" if bound else "", a.ranks,
             max(tot_h / a.ranks, longest)))
    print("not costed: FIRE packings, softdisk modulus of every packing, "
          "softdisk corr and mips; the reversal runs go as processes on one "
          "machine even under --mpirun")
    shutil.rmtree(tmp)


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("what", choices=("run", "dry", "doc"))
    p.add_argument("--profile", required=True)
    p.add_argument("--bin", default=os.path.join(ROOT, "build", "softdisk"))
    p.add_argument("--powfit", default=os.path.join(ROOT, "build", "tools", "powfit"))
    p.add_argument("--out", default=None)
    p.add_argument("--doc", default=os.path.join(ROOT, "docs", "paper.md"))
    p.add_argument("--docdir", default=None)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--ranks", type=int, default=64)
    p.add_argument("--mpirun", default="",
                   help="e.g. 'mpirun -n 64': ensembles under softdisk-mpi")
    p.add_argument("--mpibin", default=os.path.join(ROOT, "build", "softdisk-mpi"))
    a = p.parse_args()
    if a.out is None:
        a.out = os.path.join(ROOT, "build", "reproduce-paper-" + a.profile)
    if not os.access(a.bin, os.X_OK):
        die("no %s (run make first)" % a.bin)
    if a.what == "run":
        cmd_run(a)
    elif a.what == "dry":
        cmd_dry(a)
    else:
        import paper_doc
        paper_doc.write(a, configs(a.profile))


if __name__ == "__main__":
    main()
