#!/usr/bin/env bash
# The body of `make bench-ensemble` (docs/ensemble.md, "Measured
# scaling"): the wall time of one SS ensemble (N = 1024, 8 seeds, 3 rates,
# 24 members) under `--jobs 1`, `--jobs 2`, `mpirun -n 1` and `mpirun -n 2`,
# ROUNDS rounds (default 3) with the four launchers interleaved, each into
# a fresh folder. Prints a markdown table of medians (and ranges) of the
# wall time and of the CPU time, the efficiency T1 / (2 T2) of each
# launcher, the load average before and after, and whether every
# launcher's files are the bytes of `--jobs 1`.
#
#   tools/bench_ensemble.sh   (BIN=build/softdisk MPIBIN=build/softdisk-mpi
#                              ROUNDS=3 OUT=build/bench/ensemble)
#
# REPORT_ONLY=1 prints the table of the runs already in OUT again.
#
# Without MPIBIN (or without mpirun) the two MPI rows are left out and
# the table says so. Benchmarks never run in `make check`.
set -euo pipefail

BIN=${BIN:-build/softdisk}
MPIBIN=${MPIBIN:-build/softdisk-mpi}
ROUNDS=${ROUNDS:-3}
OUT=${OUT:-build/bench/ensemble}
die() { echo "bench-ensemble: $*" >&2; exit 1; }
[ -x "$BIN" ] || die "no $BIN (run make first)"
case $ROUNDS in '' | *[!0-9]* | 0) die "ROUNDS=$ROUNDS is not a positive integer" ;; esac
mpi=1
{ [ -x "$MPIBIN" ] && command -v mpirun >/dev/null; } || mpi=0
export OMP_NUM_THREADS=1
BIN=$(realpath "$BIN")
[ $mpi = 1 ] && MPIBIN=$(realpath "$MPIBIN")
launchers="j1 j2"
[ $mpi = 1 ] && launchers="$launchers m1 m2"
if [ "${REPORT_ONLY:-0}" = 1 ]; then
    cd "$OUT" || die "REPORT_ONLY=1: no $OUT"
else
rm -rf "$OUT"
mkdir -p "$OUT"
cd "$OUT"
cat > scene.ini <<'EOF'
scene = ss
n = 1024
phi = 0.9
dt = 0.1
strain = 1
transient = 0.2
sample_every = 20
checkpoint_every = 500
seeds = 1:8
rates = 1e-3,3e-3,1e-2
EOF
run() { # launcher, folder
    case $1 in
    j1) "$BIN" ensemble scene.ini --quiet --jobs 1 out="$2" ;;
    j2) "$BIN" ensemble scene.ini --quiet --jobs 2 out="$2" ;;
    m1) mpirun -n 1 "$MPIBIN" ensemble scene.ini --quiet out="$2" ;;
    m2) mpirun -n 2 "$MPIBIN" ensemble scene.ini --quiet out="$2" ;;
    esac
}
cut -d' ' -f1-3 /proc/loadavg > load-before
TIMEFORMAT='%R %U %S'
for r in $(seq 1 "$ROUNDS"); do
    for l in $launchers; do
        echo "bench-ensemble: round $r/$ROUNDS, $l" >&2
        { time run "$l" "$l-$r" > "$l-$r.stdout"; } 2> "$l-$r.time"
    done
done
cut -d' ' -f1-3 /proc/loadavg > load-after
fi
load0=$(cat load-before)
load1=$(cat load-after)
files="ensemble.csv members.csv fit.txt summary.txt failures.txt
    n-1024/seed-5/rate-0.003/series.csv n-1024/seed-8/packing.xyz"
same() { # folder: identical to j1-1?
    for f in $files; do cmp -s "j1-1/$f" "$1/$f" || return 1; done
    # stdout names the out folder: compared with it replaced.
    sed "s|^files $1/|files j1-1/|" "$1.stdout" | cmp -s j1-1.stdout -
}
median() { sort -g | awk '{ v[NR] = $1 } END {
    if (NR % 2) print v[(NR + 1) / 2]; else print (v[NR / 2] + v[NR / 2 + 1]) / 2 }'; }
range() { sort -g | awk 'NR == 1 { lo = $1 } { hi = $1 } END { printf "%s … %s", lo, hi }'; }
wall() { for r in $(seq 1 "$ROUNDS"); do awk '{ print $1 }' "$1-$r.time"; done; }
cpu() { for r in $(seq 1 "$ROUNDS"); do awk '{ print $2 + $3 }' "$1-$r.time"; done; }
name() { case $1 in j1) echo '`--jobs 1`' ;; j2) echo '`--jobs 2`' ;;
    m1) echo '`mpirun -n 1`' ;; m2) echo '`mpirun -n 2`' ;; esac; }
t1=$(wall j1 | median)
echo "| run | wall [s], median of $ROUNDS (range) | CPU, user + sys [s], median | T1 / (K T_K) | files and stdout |"
echo "|---|---|---|---|---|"
for l in $launchers; do
    ident=identical
    for r in $(seq 1 "$ROUNDS"); do same "$l-$r" || ident=DIFFERENT; done
    [ "$l" = j1 ] && ident="reference (rounds 2.. $ident)"
    k=${l#?}
    eff=$(awk -v a="$t1" -v b="$(wall "$l" | median)" -v k="$k" 'BEGIN { printf "%.2f", a / (k * b) }')
    echo "| $(name "$l") | $(wall "$l" | median) ($(wall "$l" | range)) | $(cpu "$l" | median) | $eff | $ident |"
done
[ $mpi = 1 ] || echo "(no $MPIBIN or no mpirun: the MPI rows are not measured)"
echo
echo "Load average (1, 5, 15 min) before: $load0; after: $load1; $(getconf _NPROCESSORS_ONLN) cores."
echo "T1 is the median wall time of \`--jobs 1\`; T1 / (K T_K) is the efficiency on K processes."
