#!/usr/bin/env bash
# Speed against error (physics.md §8): the body of `make bench-accuracy`.
#
#   tools/bench_accuracy.sh            (BIN=build/softdisk OUT=build/bench)
#
# Two scenes, both harmonic, N = 1024, each from one packing of
# `softdisk init` (seed 7) brought to steady flow by a pre-run (Heun,
# dt = 0.1):
#   ss   simple shear, phi = 0.9, gdot = 1e-4 (pre-run: strain 0.3);
#        observable sigma (eps/r0^2);
#   cpv  SRF at constant parallel velocity, phi = 0.925, vpar = 1e-3
#        (pre-run: 1000 t0; directions from seed 1); observable f (eps/r0).
# For euler and heun and dt over GRID, stopping at the first dt the run
# refuses (softdisk refuses dt >= 2/lambda_max):
#   (a) trajectory error: a run of T_TRAJ from the steady state; the rms
#       over disks of the minimum-image (Lees-Edwards aware) difference of
#       final.xyz from Heun at REF_TRAJ_DT (itself checked against Heun at
#       REF_TRAJ_DT/2), in r0 and relative to the rms displacement of the
#       reference over T_TRAJ.
#   (b) error of the time average over a window of SEG_SS (SEG_CPV)
#       segments of SEG_T each. The reference is one continuous Heun run at
#       REF_MEAN_DT, made segment by segment; every segment of a tested
#       run starts from the reference's state at the start of that segment.
#       The comparison is paired: d_k = obs(t_k) - obs_ref(t_k) (reference
#       linearly interpolated to the run's sample times), and the error bar
#       of mean(d) is the block-averaging error of the d series, far smaller
#       than the error bar of either mean while the two trajectories stay
#       together. They do not stay together for long: a position difference
#       of any size (even 1e-12 r0) grows through the plastic events and
#       after ~2000 t0 (ss) or ~700 t0 (cpv) the two runs are different
#       samples of the flow. Hence the restarts every SEG_T = 510 t0. The
#       unpaired bar sqrt(err^2 + ref_err^2) is reported too.
# Wall time: the elapsed time of the whole `softdisk run` processes (start,
# reading the state, the lambda_max power iteration of every start state,
# every step, sampling every ~1 t0, the default checkpoints every 10000
# steps with their stability re-check, writing the files), one run at a
# time, summed over the segments; cpu = user + sys of the same processes.
#
# Writes OUT/accuracy.csv, OUT/accuracy.png, OUT/accuracy.md (each to a
# temporary name, then renamed) and keeps the run folders in
# OUT/accuracy-runs/. Prints one line per reference run and per grid point.
set -euo pipefail
export LC_ALL=C

BIN=${BIN:-build/softdisk}
OUT=${OUT:-build/bench}
# dt grid (t0); every value must divide T_TRAJ and SEG_T exactly.
GRID=${GRID:-"0.01 0.02 0.05 0.1 0.2 0.4 0.6 0.85 1.0 1.2 1.5 1.7 2.0"}
T_TRAJ=${T_TRAJ:-102} # t0: the least common multiple of the grid
SEG_T=${SEG_T:-510}   # t0: one window segment (strain 0.051 in ss)
SEG_SS=${SEG_SS:-10}  # segments: 5100 t0, strain 0.51
SEG_CPV=${SEG_CPV:-4} # segments: 2040 t0, gdot_R t = 1.8
REF_TRAJ_DT=${REF_TRAJ_DT:-0.001}
REF_MEAN_DT=${REF_MEAN_DT:-0.005}

[ -x "$BIN" ] || { echo "bench-accuracy: $BIN not found: run make" >&2; exit 1; }
command -v gnuplot >/dev/null 2>&1 ||
    "$(dirname "$0")/../scripts/ensure-deps.sh" gnuplot-nox
mkdir -p "$OUT"
BIN=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")
OUT=$(cd "$OUT" && pwd)
RUNS=$OUT/accuracy-runs
rm -rf "$RUNS"
mkdir -p "$RUNS"
ROWS=$RUNS/rows.csv
: >"$ROWS"
START_S=$(date +%s)

# ---------------------------------------------------------------- helpers

# steps LEN DT: LEN/DT when it is a whole number, else an error.
steps() {
    awk -v l="$1" -v d="$2" 'BEGIN {
        n = int(l / d + 0.5)
        if (n < 1 || (n * d - l) ^ 2 > (1e-9 * l) ^ 2) exit 1
        printf "%d\n", n }' ||
        { echo "bench-accuracy: dt = $2 does not divide $1" >&2; exit 1; }
}

# every DT: sample_every so that rows come every ~1 t0 (at least 1 step).
every() { awk -v d="$1" 'BEGIN { n = int(1 / d + 0.5); print (n < 1 ? 1 : n) }'; }

# calc EXPR: EXPR evaluated by awk, printed with %.4g.
calc() { awk "BEGIN { printf \"%.4g\n\", $1 }"; }

# drive SCENE: the scene's keys of the parameter file.
drive() {
    case $1 in
    ss) printf 'scene = ss\ngdot = 1e-4\n' ;;
    cpv) printf 'scene = srf-cpv\nvpar = 1e-3\nseed = 1\n' ;;
    esac
}

# run NAME SCENE METHOD DT STEPS INIT: one timed `softdisk run` into
# $RUNS/NAME. Sets RC (exit status), WALL, CPU (s) and MSG (its last
# stderr line). A parameter error (status 2) is a bug here: stop.
run() {
    local name=$1 scene=$2 method=$3 dt=$4 nsteps=$5 init=$6
    local d=$RUNS/$name u s
    {
        echo "# bench-accuracy: $name"
        drive "$scene"
        echo "potential = harmonic"
        echo "init = $init"
        echo "integrator = $method"
        echo "dt = $dt"
        echo "steps = $nsteps"
        echo "transient = 0"
        echo "sample_every = $(every "$dt")"
        echo "out = $d"
    } >"$d.ini"
    local TIMEFORMAT='%3R %3U %3S'
    set +e
    { time "$BIN" run "$d.ini" --force --quiet >"$d.stdout" 2>"$d.stderr"; } 2>"$d.time"
    RC=$?
    set -e
    read -r WALL u s <"$d.time"
    CPU=$(awk -v u="$u" -v s="$s" 'BEGIN { printf "%.3f", u + s }')
    MSG=$(tail -n 1 "$d.stderr")
    if [ "$RC" -eq 2 ]; then
        echo "bench-accuracy: $name: $MSG" >&2
        exit 1
    fi
}

# must_run ...: run, and stop the benchmark if the run fails.
must_run() {
    run "$@"
    [ "$RC" -eq 0 ] || { echo "bench-accuracy: $1: $MSG" >&2; exit 1; }
}

# key FILE NAME: the first value after NAME at the start of a line.
key() { awk -v k="$2" '$1 == k { print $2; exit }' "$1"; }

# posdiff A B CHECK: the rms over disks of the minimum-image difference
# B - A of two state files (file order = disk order), in r0. Lees-Edwards
# (physics.md §4) with the box side and offset of B: dy beyond L/2 moves by L
# and dx by the offset, then dx by L. With CHECK = 1 both files must have
# the same box and offset (the same strain).
POSDIFF='
function lattice(line, v,   s) {
    s = line; sub(/.*Lattice="/, "", s); sub(/".*/, "", s)
    split(s, v, " ")
}
function rint(v) { return v >= 0 ? int(v + 0.5) : -int(-v + 0.5) }
function bad(what) { printf "posdiff: %s: %s\n", FILENAME, what > "/dev/stderr"; err = 1; exit 1 }
FNR == 1 { if (NR == FNR) n1 = $1 + 0; else if ($1 + 0 != n1) bad("N differs"); next }
FNR == 2 {
    lattice($0, v)
    if (NR == FNR) { L1 = v[1] + 0; D1 = v[4] + 0; next }
    L = v[1] + 0; D = v[4] + 0
    if (L != L1) bad("box side differs")
    if (check && (D - D1) ^ 2 > (1e-9 * L) ^ 2) bad("offset differs")
    next
}
NR == FNR { x[FNR] = $2; y[FNR] = $3; next }
{
    dx = $2 - x[FNR]; dy = $3 - y[FNR]
    if (dy > L / 2) { dy -= L; dx -= D } else if (dy < -L / 2) { dy += L; dx += D }
    dx -= L * rint(dx / L)
    sum += dx * dx + dy * dy; m++
}
END {
    if (err) exit 1
    if (m != n1) { print "posdiff: disk count" > "/dev/stderr"; exit 1 }
    printf "%.6e\n", sqrt(sum / m)
}'
posdiff() { awk -v check="$3" "$POSDIFF" "$1" "$2"; }

# paired COL REF_0 RUN_0 REF_1 RUN_1 ...: the segments of the reference
# and of a run, column COL of their series.csv. Rows at t = 0 of segments
# after the first are left out (they repeat the previous segment's end).
# Prints the mean of d = run - ref (the reference interpolated linearly
# to the run's sample times) and its error, then the mean and error of
# the run and of the reference; errors are block averages computed as
# src/analysis/stats.c does (Flyvbjerg-Petersen: pair blocks while at least 32,
# stop at the first level with B^3 > 2n(e_B/e_0)^4), which reproduces
# summary.txt.
PAIRED='
BEGIN { FS = ","; n = 0; nref = 0 }
FNR == 1 {
    file++; c = 0; tc = 0; j = 1
    if (file % 2 == 1) nr = 0
    for (i = 1; i <= NF; i++) { if ($i == col) c = i; if ($i == "t[t0]") tc = i }
    if (!c || !tc) { printf "paired: no column %s in %s\n", col, FILENAME > "/dev/stderr"; exit 1 }
    next
}
file % 2 == 1 {
    nr++; rt[nr] = $tc + 0; rv[nr] = $c + 0
    if (file == 1 || rt[nr] > 0) ref[nref++] = $c + 0
    next
}
{
    t = $tc + 0
    if (file > 2 && t == 0) next
    while (j < nr && rt[j + 1] <= t) j++
    if (j == nr) r = rv[nr]
    else {
        w = (t - rt[j]) / (rt[j + 1] - rt[j])
        if (w < 0) w = 0
        r = rv[j] + w * (rv[j + 1] - rv[j])
    }
    x[n] = $c + 0; d[n] = x[n] - r; n++
}
function block(a, m,   b, i, mean, e0, e, bm, k, ratio, n0) {
    n0 = m; mean = 0
    for (i = 0; i < m; i++) { b[i] = a[i]; mean += a[i] }
    mean /= m; MEAN = mean
    e0 = level(b, m, mean); e = e0; k = 0
    while (m >= 32) {
        m = int(m / 2); k++; bm = 0
        for (i = 0; i < m; i++) { b[i] = 0.5 * (b[2 * i] + b[2 * i + 1]); bm += b[i] }
        bm /= m
        e = level(b, m, bm)
        ratio = e0 > 0 ? e / e0 : 0
        if ((2 ^ k) ^ 3 > 2 * n0 * ratio ^ 4) break
    }
    return e0 > 0 ? e : 0
}
function level(b, m, mean,   i, v) {
    v = 0
    for (i = 0; i < m; i++) v += (b[i] - mean) ^ 2
    return sqrt(v / m / (m - 1))
}
END {
    if (n < 2 || nref < 2) { print "paired: fewer than 2 samples" > "/dev/stderr"; exit 1 }
    ed = block(d, n); md = MEAN
    ex = block(x, n); mx = MEAN
    er = block(ref, nref); mr = MEAN
    printf "%.10e %.6e %.12e %.6e %.12e %.6e\n", md, ed, mx, ex, mr, er
}'
paired() { local c=$1; shift; awk -v col="$c" "$PAIRED" "$@"; }

# ------------------------------------------------------------- the scenes

obs_col() { case $1 in ss) echo 'sigma[eps/r0^2]' ;; cpv) echo 'f[eps/r0]' ;; esac; }
nseg() { case $1 in ss) echo "$SEG_SS" ;; cpv) echo "$SEG_CPV" ;; esac; }

# The CSV: one row per scene, method and dt; the references as rows with
# role ref_traj, ref_traj_half, ref_mean, and the fixed cost of a run as
# role overhead. obs = the unit of the observable column.
HEADER='scene,method,role,dt[t0],margin_max[dt*lambda_max/2],lambda_max[eps/r0^2],steps_T,wall_T[s],cpu_T[s],traj_err[r0],disp_rms[r0],traj_rel[traj_err/disp_rms],traj_order[dlog(err)/dlog(dt)],segments,steps_W,wall_W[s],cpu_W[s],observable,mean[obs],err[obs],ref_mean[obs],ref_err[obs],diff[obs],diff_err[obs],rel_err[diff/ref_mean],rel_err_bar[diff_err/ref_mean],unpaired_rel_bar[sqrt(err^2+ref_err^2)/ref_mean],end_traj_err_max[r0],status'

# row NAME=VALUE ...: a CSV row; columns not given are NA.
row() {
    awk -v hdr="$HEADER" 'BEGIN {
        nh = split(hdr, h, ",")
        for (i = 1; i < ARGC; i++) { p = index(ARGV[i], "="); v[substr(ARGV[i], 1, p - 1)] = substr(ARGV[i], p + 1) }
        for (i = 1; i <= nh; i++) {
            name = h[i]; sub(/\[.*/, "", name)
            printf "%s%s", (i > 1 ? "," : ""), ((name in v) && v[name] != "" ? v[name] : "NA")
        }
        printf "\n"
    }' "$@" >>"$ROWS"
}

nline=0
progress() { nline=$((nline + 1)); printf 'bench-accuracy: [%3d] %s\n' "$nline" "$*"; }
nruns=0

bench_scene() {
    local scene=$1 phi=$2 prelen=$3 obs K pk start k
    obs=$(obs_col "$scene")
    K=$(nseg "$scene")
    pk=$RUNS/$scene-packing.xyz
    start=$RUNS/$scene-start.xyz
    "$BIN" init --n 1024 --phi "$phi" --potential harmonic --seed 7 --quiet \
        -o "$pk" >"$RUNS/$scene-packing.txt"
    progress "$scene packing: N = 1024, phi = $phi, p0 = $(key "$RUNS/$scene-packing.txt" p0)"
    must_run "$scene-pre" "$scene" heun 0.1 "$(steps "$prelen" 0.1)" "$pk"
    cp "$RUNS/$scene-pre/final.xyz" "$start"
    progress "$scene pre-run heun dt=0.1 for $prelen t0: $WALL s wall"
    must_run "$scene-overhead" "$scene" heun 0.1 1 "$start"
    row scene="$scene" method=heun role=overhead dt=0.1 steps_T=1 wall_T="$WALL" \
        cpu_T="$CPU" lambda_max="$(key "$RUNS/$scene-overhead/summary.txt" lambda_max)" \
        status=reference
    progress "$scene fixed cost of a run (start-up, lambda_max, 1 step, output): $WALL s wall"
    nruns=$((nruns + 3))

    # (a) the trajectory reference and its own error
    local rt rh rerr disp h
    must_run "$scene-ref-traj" "$scene" heun "$REF_TRAJ_DT" "$(steps "$T_TRAJ" "$REF_TRAJ_DT")" "$start"
    rt=$RUNS/$scene-ref-traj/final.xyz
    disp=$(posdiff "$start" "$rt" 0)
    row scene="$scene" method=heun role=ref_traj dt="$REF_TRAJ_DT" \
        steps_T="$(steps "$T_TRAJ" "$REF_TRAJ_DT")" wall_T="$WALL" cpu_T="$CPU" \
        disp_rms="$disp" status=reference
    h=$(awk -v d="$REF_TRAJ_DT" 'BEGIN { printf "%.10g", d / 2 }')
    must_run "$scene-ref-traj-half" "$scene" heun "$h" "$(steps "$T_TRAJ" "$h")" "$start"
    rh=$RUNS/$scene-ref-traj-half/final.xyz
    rerr=$(posdiff "$rh" "$rt" 1)
    row scene="$scene" method=heun role=ref_traj_half dt="$h" \
        steps_T="$(steps "$T_TRAJ" "$h")" wall_T="$WALL" cpu_T="$CPU" \
        traj_err="$rerr" disp_rms="$disp" traj_rel="$(calc "$rerr / $disp")" status=reference
    progress "$scene trajectory reference heun dt=$REF_TRAJ_DT over $T_TRAJ t0: $(calc "$rerr") r0 from dt=$h (rms displacement $(calc "$disp") r0)"
    nruns=$((nruns + 2))

    # (b) the reference of the time average: one trajectory in K segments;
    # segment k starts from state k (state 0 = the steady state).
    local -a seg_init seg_ref
    local nseg_steps wsum=0 csum=0 lam lmax=0 mmax=0
    nseg_steps=$(steps "$SEG_T" "$REF_MEAN_DT")
    seg_init[0]=$start
    for ((k = 0; k < K; k++)); do
        must_run "$scene-ref-mean-$k" "$scene" heun "$REF_MEAN_DT" "$nseg_steps" "${seg_init[k]}"
        seg_ref[k]=$RUNS/$scene-ref-mean-$k
        seg_init[k+1]=${seg_ref[k]}/final.xyz
        lam=$(key "${seg_ref[k]}/summary.txt" lambda_max)
        lmax=$(awk -v a="$lmax" -v b="$lam" 'BEGIN { print (b + 0 > a + 0 ? b : a) }')
        wsum=$(awk -v a="$wsum" -v b="$WALL" 'BEGIN { print a + b }')
        csum=$(awk -v a="$csum" -v b="$CPU" 'BEGIN { print a + b }')
        progress "$scene mean reference heun dt=$REF_MEAN_DT, segment $((k + 1))/$K ($SEG_T t0): $WALL s wall, lambda_max $lam"
        nruns=$((nruns + 1))
    done
    local refs=() res ref_mean ref_err
    for ((k = 0; k < K; k++)); do refs+=("${seg_ref[k]}/series.csv" "${seg_ref[k]}/series.csv"); done
    res=$(paired "$obs" "${refs[@]}")
    read -r _ _ _ _ ref_mean ref_err <<<"$res"
    row scene="$scene" method=heun role=ref_mean dt="$REF_MEAN_DT" \
        margin_max="$(calc "$REF_MEAN_DT * $lmax / 2")" lambda_max="$lmax" \
        segments="$K" steps_W=$((K * nseg_steps)) wall_W="$wsum" cpu_W="$csum" \
        observable="$obs" mean="$ref_mean" err="$ref_err" ref_mean="$ref_mean" \
        ref_err="$ref_err" status=reference
    progress "$scene mean reference: $obs = $(calc "$ref_mean") +- $(calc "$ref_err") over $((K * SEG_T)) t0 ($(calc "$wsum") s wall); largest lambda_max $lmax"

    local method dt nT tw tc te order pe pd status pairs ete ok
    local mean err diff bar
    for method in euler heun; do
        pe=""
        pd=""
        for dt in $GRID; do
            nT=$(steps "$T_TRAJ" "$dt")
            run "$scene-$method-$dt-T" "$scene" "$method" "$dt" "$nT" "$start"
            nruns=$((nruns + 1))
            status=ok
            if [ "$RC" -ne 0 ]; then
                # Refused before a row (dt >= 2/lambda_max) or stopped.
                status=failed
                case $MSG in
                *"above the stability limit"*) status=refused ;;
                *"rose to"*) status=refused_midrun ;;
                esac
                lam=$(printf '%s\n' "$MSG" | sed -n 's/.*2\/lambda_max = \([0-9.e+-]*\).*/\1/p')
                [ -n "$lam" ] && lam=$(calc "2 / $lam")
                row scene="$scene" method="$method" role=grid dt="$dt" \
                    margin_max="$(printf '%s\n' "$MSG" | sed -n 's/.*margin dt\*lambda_max\/2 = \([0-9.e+-]*\).*/\1/p')" \
                    lambda_max="$lam" steps_T="$nT" wall_T="$WALL" cpu_T="$CPU" \
                    observable="$obs" ref_mean="$ref_mean" ref_err="$ref_err" status="$status"
                progress "$scene $method dt=$dt: $status: $MSG"
                break
            fi
            tw=$WALL
            tc=$CPU
            lmax=$(key "$RUNS/$scene-$method-$dt-T/summary.txt" lambda_max)
            te=$(posdiff "$rt" "$RUNS/$scene-$method-$dt-T/final.xyz" 1)
            order=$(awk -v e="$te" -v d="$dt" -v pe="$pe" -v pd="$pd" 'BEGIN {
                if (pe == "" || e <= 0 || pe <= 0) print "NA"
                else printf "%.3f\n", log(e / pe) / log(d / pd) }')
            pe=$te
            pd=$dt

            # the window, segment by segment from the reference's states
            pairs=()
            wsum=0
            csum=0
            ete=0
            ok=1
            for ((k = 0; k < K; k++)); do
                local wd=$RUNS/$scene-$method-$dt-W$k
                run "$scene-$method-$dt-W$k" "$scene" "$method" "$dt" \
                    "$(steps "$SEG_T" "$dt")" "${seg_init[k]}"
                nruns=$((nruns + 1))
                wsum=$(awk -v a="$wsum" -v b="$WALL" 'BEGIN { print a + b }')
                csum=$(awk -v a="$csum" -v b="$CPU" 'BEGIN { print a + b }')
                if [ "$RC" -ne 0 ]; then
                    status=failed
                    case $MSG in
                    *"above the stability limit"*) status=refused ;;
                    *"rose to"*) status=refused_midrun ;;
                    esac
                    status="$status(segment $((k + 1)))"
                    ok=0
                    break
                fi
                lam=$(key "$wd/summary.txt" lambda_max)
                lmax=$(awk -v a="$lmax" -v b="$lam" 'BEGIN { print (b + 0 > a + 0 ? b : a) }')
                pairs+=("${seg_ref[k]}/series.csv" "$wd/series.csv")
                ete=$(awk -v a="$ete" -v b="$(posdiff "${seg_ref[k]}/final.xyz" "$wd/final.xyz" 1)" \
                    'BEGIN { print (b + 0 > a + 0 ? b : a) }')
            done
            if [ "$ok" -eq 0 ]; then
                row scene="$scene" method="$method" role=grid dt="$dt" \
                    margin_max="$(calc "$dt * $lmax / 2")" lambda_max="$lmax" steps_T="$nT" \
                    wall_T="$tw" cpu_T="$tc" traj_err="$te" disp_rms="$disp" \
                    traj_rel="$(calc "$te / $disp")" traj_order="$order" segments="$K" \
                    wall_W="$wsum" cpu_W="$csum" observable="$obs" ref_mean="$ref_mean" \
                    ref_err="$ref_err" status="$status"
                progress "$scene $method dt=$dt: window $status: $MSG"
                break
            fi
            res=$(paired "$obs" "${pairs[@]}")
            read -r diff bar mean err _ _ <<<"$res"
            row scene="$scene" method="$method" role=grid dt="$dt" \
                margin_max="$(calc "$dt * $lmax / 2")" lambda_max="$lmax" steps_T="$nT" \
                wall_T="$tw" cpu_T="$tc" traj_err="$te" disp_rms="$disp" \
                traj_rel="$(calc "$te / $disp")" traj_order="$order" segments="$K" \
                steps_W=$((K * $(steps "$SEG_T" "$dt"))) wall_W="$wsum" cpu_W="$csum" \
                observable="$obs" mean="$mean" err="$err" ref_mean="$ref_mean" \
                ref_err="$ref_err" diff="$diff" diff_err="$bar" \
                rel_err="$(calc "$diff / $ref_mean")" rel_err_bar="$(calc "$bar / $ref_mean")" \
                unpaired_rel_bar="$(calc "sqrt($err * $err + $ref_err * $ref_err) / $ref_mean")" \
                end_traj_err_max="$ete" status=ok
            progress "$scene $method dt=$dt (margin $(calc "$dt * $lmax / 2")): traj err $(calc "$te") r0 ($tw s); mean rel err $(calc "$diff / $ref_mean") +- $(calc "$bar / $ref_mean") ($(calc "$wsum") s, $K runs)"
        done
    done
}

for dt in $GRID; do
    steps "$T_TRAJ" "$dt" >/dev/null
    steps "$SEG_T" "$dt" >/dev/null
done
steps "$SEG_T" "$REF_MEAN_DT" >/dev/null
steps "$T_TRAJ" "$REF_TRAJ_DT" >/dev/null
bench_scene ss 0.9 3000
bench_scene cpv 0.925 1000

# ---------------------------------------------------------------- outputs

# accuracy.csv: a comment line with the set-up, the header, the rows.
{
    echo "# softdisk bench-accuracy: N = 1024 harmonic; ss phi = 0.9 gdot = 1e-4 (observable sigma, eps/r0^2); cpv phi = 0.925 vpar = 1e-3 (observable f, eps/r0); trajectory runs T = $T_TRAJ t0 vs heun dt = $REF_TRAJ_DT; windows of $SEG_SS (ss) and $SEG_CPV (cpv) segments of $SEG_T t0 vs heun dt = $REF_MEAN_DT; wall = elapsed s of the whole softdisk run processes"
    echo "$HEADER"
    cat "$ROWS"
} >"$OUT/.accuracy.csv.tmp"
mv "$OUT/.accuracy.csv.tmp" "$OUT/accuracy.csv"

# The column of each header name (without its unit), for the awk below.
COLS=$(echo "$HEADER" | awk -F, '{ for (i = 1; i <= NF; i++) { n = $i; sub(/\[.*/, "", n); printf "%s=%d ", n, i } }')

# Plot data: one file per scene and method, the grid rows that ran:
# dt, wall_T, traj_err, wall_W, |rel_err|, its bar's low and high ends.
mkdir -p "$RUNS/plot"
for scene in ss cpv; do
    for method in euler heun; do
        awk -F, -v s="$scene" -v m="$method" -v cols="$COLS" '
            BEGIN { n = split(cols, a, " "); for (i = 1; i <= n; i++) { split(a[i], p, "="); C[p[1]] = p[2] } }
            $1 == s && $2 == m && $3 == "grid" && $C["status"] == "ok" {
                r = $C["rel_err"]; r = r < 0 ? -r : r; b = $C["rel_err_bar"]
                lo = r > b ? r - b : r / 10
                printf "%s %s %s %s %.6e %.6e %.6e\n", $C["dt"], $C["wall_T"], $C["traj_err"], $C["wall_W"], r, lo, r + b
            }' "$ROWS" >"$RUNS/plot/$scene-$method.dat"
    done
done
cat >"$RUNS/plot/accuracy.gp" <<GP
# bench-accuracy plot: error against wall time, labels = dt (t0).
set terminal pngcairo size 1400,600 font ',10'
set output '$OUT/.accuracy.png.tmp'
set multiplot layout 1,2 title 'softdisk speed against error: N = 1024 harmonic; ss phi = 0.9 gdot = 1e-4, cpv phi = 0.925 vpar = 1e-3 (labels: dt / t0)'
set logscale xy
set format y '10^{%L}'
set grid
set key bottom left
set xlabel 'wall time of the run(s) [s]'
set ylabel 'trajectory error at T = $T_TRAJ t0, rms over disks [r0]'
set title 'trajectory error vs Heun dt = $REF_TRAJ_DT'
d = '$RUNS/plot/'
plot d.'ss-euler.dat' using 2:3 with linespoints pt 5 lc 1 title 'ss euler', \\
     d.'ss-heun.dat' using 2:3 with linespoints pt 7 lc 2 title 'ss heun', \\
     d.'cpv-euler.dat' using 2:3 with linespoints pt 4 lc 3 title 'cpv euler', \\
     d.'cpv-heun.dat' using 2:3 with linespoints pt 6 lc 4 title 'cpv heun', \\
     for [f in 'ss-euler ss-heun cpv-euler cpv-heun'] d.f.'.dat' using 2:3:1 with labels offset char 1.2,0.5 font ',7' notitle
set ylabel '|mean - mean_{ref}| / mean_{ref}   (sigma for ss, f for cpv)'
set title "time average over ss $((SEG_SS * SEG_T)) t0, cpv $((SEG_CPV * SEG_T)) t0 vs Heun dt = $REF_MEAN_DT\nbars: paired error (lower end at 1/10 of the value when the bar is larger)"
set arrow 1 from graph 0, first 0.01 to graph 1, first 0.01 nohead dt 2 lc rgb 'black'
set label 1 '1%' at graph 0.02, first 0.013
set yrange [*:0.03]
plot d.'ss-euler.dat' using 4:5:6:7 with yerrorlines pt 5 lc 1 title 'ss euler', \\
     d.'ss-heun.dat' using 4:5:6:7 with yerrorlines pt 7 lc 2 title 'ss heun', \\
     d.'cpv-euler.dat' using 4:5:6:7 with yerrorlines pt 4 lc 3 title 'cpv euler', \\
     d.'cpv-heun.dat' using 4:5:6:7 with yerrorlines pt 6 lc 4 title 'cpv heun', \\
     for [f in 'ss-euler ss-heun cpv-euler cpv-heun'] d.f.'.dat' using 4:5:1 with labels offset char 1.2,0.5 font ',7' notitle
unset multiplot
GP
gnuplot "$RUNS/plot/accuracy.gp"
mv "$OUT/.accuracy.png.tmp" "$OUT/accuracy.png"

# accuracy.md: the table and the conclusions, from the rows.
ELAPSED=$(($(date +%s) - START_S))
awk -F, -v cols="$COLS" -v T="$T_TRAJ" -v segt="$SEG_T" -v kss="$SEG_SS" \
    -v kcpv="$SEG_CPV" -v rtd="$REF_TRAJ_DT" -v rmd="$REF_MEAN_DT" \
    -v elapsed="$ELAPSED" -v nruns="$nruns" '
function g(x, f) { return (x == "NA" || x == "") ? "–" : sprintf(f, x) }
function abs(x) { return x < 0 ? -x : x }
function v(k, name) { return R[k, C[name]] }
function slope(nn, sx, sy, sxx, sxy) {
    if (nn < 2) return "– (unresolved: below the paired bars)"
    return sprintf("%.2f", (nn * sxy - sx * sy) / (nn * sxx - sx * sx))
}
BEGIN { nc = split(cols, a, " "); for (i = 1; i <= nc; i++) { split(a[i], p, "="); C[p[1]] = p[2] } }
{ n++; for (i = 1; i <= NF; i++) R[n, i] = $i }
END {
    print "## Speed against error (`make bench-accuracy`)"
    print ""
    print "N = 1024, harmonic, from one `softdisk init` packing (seed 7) per scene, brought to steady"
    print "flow by a pre-run (Heun, Δt = 0.1): **ss** simple shear, φ = 0.9, γ̇ = 1e-4 (pre-run to strain"
    print "0.3), observable σ [ε/r0²]; **cpv** SRF-CPV, φ = 0.925, v∥ = 1e-3 (pre-run 1000 t0, directions"
    print "from seed 1), observable f [ε/r0]."
    print ""
    printf "- *traj err*: rms over disks of the minimum-image (Lees–Edwards) position difference after\n"
    printf "  T = %s t0 from the steady state, against Heun at Δt = %s; *rel.* = relative to the rms\n", T, rtd
    printf "  displacement of the reference over T; *order* = local slope d log(err)/d log(Δt).\n"
    printf "- *mean*: time average over %d segments of %s t0 (ss: %s t0 = strain %.2f) or %d (cpv: %s t0),\n", kss, segt, kss * segt, kss * segt * 1e-4, kcpv, kcpv * segt
    printf "  against one continuous Heun run at Δt = %s; each segment of a tested run starts from the\n", rmd
    printf "  reference state, so the comparison is **paired**: *rel. err* = mean(d)/ref with d = obs − obs_ref\n"
    printf "  at the same times, ± the block-averaging error of d; *unpaired* = sqrt(err² + ref_err²)/ref.\n"
    printf "  Segments, because two trajectories that differ by any amount (even 1e-12 r0) part through the\n"
    printf "  plastic events after ~2000 t0 (ss) or ~700 t0 (cpv) (seen when this benchmark was set up), and\n"
    printf "  then only the unpaired bar is left. *end* = the largest rms position difference at a segment end.\n"
    printf "- *wall*: elapsed seconds of the whole `softdisk run` processes (start-up, the λ_max power\n"
    printf "  iteration of each start state, steps, sampling every ≈ 1 t0, default checkpoints with their\n"
    printf "  stability re-check, output), one at a time on a shared 2-core machine; wall T for the trajectory\n"
    printf "  run, wall W summed over the window'"'"'s segment runs. *margin* = Δt λ_max/2, the largest over the\n"
    printf "  start states of the runs (refused from 1).\n"
    print ""
    print "| scene | method | Δt [t0] | margin | wall T [s] | traj err [r0] | rel. | order | wall W [s] | mean | rel. err ± paired | unpaired | end [r0] | status |"
    print "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|"
    for (k = 1; k <= n; k++) {
        if (v(k, "role") != "grid") continue
        printf "| %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s | %s |\n", v(k, "scene"), v(k, "method"), v(k, "dt"),
            g(v(k, "margin_max"), "%.3f"), g(v(k, "wall_T"), "%.2f"), g(v(k, "traj_err"), "%.2e"), g(v(k, "traj_rel"), "%.1e"),
            g(v(k, "traj_order"), "%.2f"), g(v(k, "wall_W"), "%.2f"), g(v(k, "mean"), "%.6g"),
            (v(k, "rel_err") == "NA" ? "–" : sprintf("%+.2e ± %.1e", v(k, "rel_err"), v(k, "rel_err_bar"))),
            g(v(k, "unpaired_rel_bar"), "%.1e"), g(v(k, "end_traj_err_max"), "%.1e"), v(k, "status")
    }
    print ""
    print "### Conclusions (measured)"
    print ""
    split("ss cpv", S, " ")
    for (si = 1; si <= 2; si++) {
        s = S[si]; name = (s == "ss") ? "σ̄" : "f̄"
        lam = ""; refused = ""; lastdt = ""; mid = ""; r001 = ""; r001dt = ""
        best = ""; bestc = 1e300; bh = ""; bhc = 1e300; gain = 1e300; worst = 0
        split("", tn); split("", tx); split("", ty); split("", txx); split("", txy)
        split("", mn); split("", mx); split("", my); split("", mxx); split("", mxy)
        split("", ete); split("", etedt); split("", e85); split("", x85); split("", b85); split("", w01)
        for (k = 1; k <= n; k++) {
            if (v(k, "scene") != s) continue
            role = v(k, "role")
            if (role == "overhead") { ovh = v(k, "wall_T"); lam0 = v(k, "lambda_max") }
            if (role == "ref_traj") { disp = v(k, "disp_rms") }
            if (role == "ref_traj_half") { rerr = v(k, "traj_err"); rtw = v(k, "wall_T") }
            if (role == "ref_mean") { rmean = v(k, "mean"); rserr = v(k, "err"); lam = v(k, "lambda_max"); rmw = v(k, "wall_W") }
            if (role != "grid") continue
            m = v(k, "method"); dt = v(k, "dt") + 0; st = v(k, "status")
            if (st == "refused" && refused == "") { refused = v(k, "dt"); refmargin = v(k, "margin_max") }
            if (st != "ok" && st != "refused") mid = mid " " m " Δt = " v(k, "dt") " " st ";"
            if (st != "ok") continue
            if (lastdt == "" || dt > lastdt + 0) { lastdt = v(k, "dt"); lastmargin = v(k, "margin_max") }
            rel = v(k, "rel_err") + 0; bar = v(k, "rel_err_bar") + 0; wall = v(k, "wall_W") + 0; cpu = v(k, "cpu_W") + 0
            if (dt == 0.85) { e85[m] = v(k, "traj_err"); m85 = v(k, "margin_max"); x85[m] = rel; b85[m] = bar }
            if (dt == 0.1) w01[m] = wall
            if (m == "heun" && (r001dt == "" || dt < r001dt + 0)) { r001 = rel; r001dt = dt }
            if (!(m in ete) || v(k, "end_traj_err_max") + 0 > ete[m] + 0) { ete[m] = v(k, "end_traj_err_max"); etedt[m] = v(k, "dt") }
            if (bar > 0 && v(k, "unpaired_rel_bar") / bar < gain) gain = v(k, "unpaired_rel_bar") / bar
            if (abs(rel) > worst) { worst = abs(rel); worstdt = m " at Δt = " v(k, "dt") }
            if (abs(rel) + 2 * bar < 0.01) {
                if (cpu < bestc) { bestc = cpu; bestw = wall; best = m " at Δt = " v(k, "dt"); bestx = rel; bestb = bar }
                if (m == "heun" && cpu < bhc) { bhc = cpu; bhw = wall; bh = v(k, "dt") }
            }
            # least-squares orders over 0.05 <= dt <= 0.4: above the floor
            # of the references, below the stability limit
            if (dt >= 0.05 && dt <= 0.4) {
                if (v(k, "traj_err") + 0 > 0) { x = log(dt); y = log(v(k, "traj_err")); tx[m] += x; ty[m] += y; txx[m] += x * x; txy[m] += x * y; tn[m]++ }
                if (abs(rel) > 2 * bar) { x = log(dt); y = log(abs(rel)); mx[m] += x; my[m] += y; mxx[m] += x * x; mxy[m] += x * y; mn[m]++ }
            }
        }
        printf "**%s.** ", s
        printf "*Stability:* λ_max is %.4g ε/r0² in the steady state the runs start from and at most %.4g over all the segment start states (it changes under flow), so the limit is 2/λ_max = %.3f t0 (%.3f at the first state); ", lam0, lam, 2 / lam, 2 / lam0
        printf "the grid ran up to Δt = %s (margin %.3f)", lastdt, lastmargin
        if (refused != "") printf " and the run refused Δt = %s (margin %s)", refused, refmargin
        if (mid != "") printf "; other stops:%s", mid
        printf ". "
        printf "Δt = 0.85 (margin %.2f) is stable: after %s t0 the trajectory is %.2g r0 (Euler) and %.2g r0 (Heun) from the reference (rms displacement %.3g r0); ", m85, T, e85["euler"], e85["heun"], disp
        printf "%s is off by %+.1e ± %.0e (Euler) and %+.1e ± %.0e (Heun), relative. ", name, x85["euler"], b85["euler"], x85["heun"], b85["heun"]
        printf "*Orders* (least squares over 0.05 ≤ Δt ≤ 0.4): trajectory Euler %s, Heun %s; %s Euler %s, Heun %s. ", \
            slope(tn["euler"], tx["euler"], ty["euler"], txx["euler"], txy["euler"]), slope(tn["heun"], tx["heun"], ty["heun"], txx["heun"], txy["heun"]), name, \
            slope(mn["euler"], mx["euler"], my["euler"], mxx["euler"], mxy["euler"]), slope(mn["heun"], mx["heun"], my["heun"], mxx["heun"], mxy["heun"])
        if (best != "")
            printf "*Cheapest* (by the CPU time of the window'"'"'s runs) with |rel. err| + 2 paired bars < 1%%: **%s** (%.2f s CPU, %.2f s wall, rel. err %+.1e ± %.0e); cheapest Heun: Δt = %s (%.2f s CPU, %.2f s wall); Heun at Δt = 0.1 takes %.2f s wall. ", best, bestc, bestw, bestx, bestb, bh, bhc, bhw, w01["heun"]
        else
            printf "No run resolves 1%% in %s. ", name
        printf "A run costs %.2f s wall before its first step (start-up, λ_max, output), a large part of the window time at large Δt. ", ovh
        wwin = (s == "ss" ? kss : kcpv) * segt
        printf "*Statistics:* the reference %s = %.5g ± %.2g itself has a statistical error of %.2f%% over %s t0 (%s 1%%); ", name, rmean, rserr, 100 * rserr / rmean, (s == "ss" ? kss : kcpv) * segt, (rserr / rmean > 0.01 ? "above" : "below")
        printf "a 1%% statistical error needs about %.0f t0 (if the error falls as 1/sqrt(time); block averaging gives a lower bound when the window is not long against the correlation time of the observable); the largest Δt error (%s, %.1e) is %.0f times smaller than the statistical one. ", wwin * (rserr / rmean / 0.01) ^ 2, worstdt, worst, rserr / rmean / worst
        printf "The paired bars are at least %.0f times smaller than the unpaired ones; at the ends of the segments the largest rms position difference from the reference is %.2g r0 (Euler, Δt = %s) and %.2g r0 (Heun, Δt = %s). ", gain, ete["euler"], etedt["euler"], ete["heun"], etedt["heun"]
        q = rmd / r001dt
        printf "*References:* Heun Δt = %s and Δt = %s differ by %.2g r0 at T (%.2f s wall for the latter); the mean reference (%.1f s wall) differs from Heun Δt = %s by %+.1e, so its own Δt error is about %.0e (Richardson, order 2).\n\n", rtd, rtd / 2, rerr, rtw, rmw, r001dt, r001, abs(r001) * q * q / (1 - q * q)
    }
    printf "The whole benchmark: %d runs, %d s of wall time.\n", nruns, elapsed
}' "$ROWS" >"$OUT/.accuracy.md.tmp"
mv "$OUT/.accuracy.md.tmp" "$OUT/accuracy.md"

echo "bench-accuracy: wrote $OUT/accuracy.csv, $OUT/accuracy.png, $OUT/accuracy.md ($ELAPSED s, $nruns runs)"
