#!/bin/sh
# make check: softdisk ensemble's launcher changes no byte. The same
# ensemble (SS, N = 64, 3 seeds, 3 rates) with --jobs 1, --jobs 2, and
# killed with SIGKILL mid-way then rerun, gives the same ensemble.csv,
# fit.txt and member series; a member whose packing is damaged is listed
# in failures.txt and the rest is reduced; --dry-run writes nothing.
# With MPIRUN and MPIBIN set (make check-mpi), also under mpirun -n 1, 2, 3.
# Usage: tests/ensemble.sh BUILD/softdisk
set -eu
bin=$(cd "$(dirname "$1")" && pwd)/$(basename "$1")
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cd "$dir"
cat > scene.ini <<'EOF'
scene = ss
n = 64
phi = 0.9
dt = 0.1
strain = 0.5
transient = 0.2
sample_every = 20
checkpoint_every = 500
seeds = 1:3
rates = 1e-3,4e-3,1.6e-2
out = e
EOF
same() { # reference folder, candidate folder, what
    for f in ensemble.csv members.csv fit.txt summary.txt failures.txt \
        n-64/seed-2/rate-0.004/series.csv n-64/seed-3/packing.xyz; do
        cmp -s "$1/$f" "$2/$f" || {
            echo "ensemble: $3: $f differs from --jobs 1" >&2
            exit 1
        }
    done
}
"$bin" ensemble scene.ini --jobs 1 --quiet > out1.txt
mv e ref
"$bin" ensemble scene.ini --jobs 2 --quiet > out2.txt
cmp -s out1.txt out2.txt || { echo "ensemble: stdout differs" >&2; exit 1; }
same ref e "--jobs 2"
rm -rf e
# SIGKILL of the whole job at a random moment before its end (retried
# until one lands before the reductions), then the same command.
landed=0
for try in 1 2 3 4 5; do
    rm -rf e
    "$bin" ensemble scene.ini --jobs 2 --quiet > /dev/null 2>&1 &
    pid=$!
    sleep 0.$(( $(od -An -N1 -tu1 /dev/urandom) % 5 + 1 ))
    pkill -KILL -P "$pid" 2>/dev/null || true
    kill -KILL "$pid" 2>/dev/null || true
    wait "$pid" 2>/dev/null || true
    if [ ! -f e/ensemble.csv ]; then landed=1; break; fi
done
[ "$landed" = 1 ] || { echo "ensemble: no SIGKILL landed before the end in 5 tries" >&2; exit 1; }
"$bin" ensemble scene.ini --jobs 2 --quiet > /dev/null
same ref e "SIGKILL and rerun"
if [ -n "${MPIRUN:-}" ]; then
    for k in 1 2 3; do
        rm -rf e
        $MPIRUN -n $k "$MPIBIN" ensemble scene.ini --quiet > /dev/null
        same ref e "mpirun -n $k"
    done
    echo "ensemble: mpirun -n 1, 2, 3 give the bytes of --jobs 1"
fi
# A damaged packing: that seed's members fail, the others are reduced.
rm -rf e
"$bin" ensemble scene.ini --jobs 2 --quiet seeds=1 > /dev/null
"$bin" ensemble scene.ini --dry-run --quiet seeds=1:2 > dry.txt
[ ! -d e/n-64/seed-2 ] || { echo "ensemble: --dry-run wrote a folder" >&2; exit 1; }
grep -q '^total .* core-hours' dry.txt || { echo "ensemble: no total in --dry-run" >&2; exit 1; }
"$bin" ensemble scene.ini --jobs 2 --quiet seeds=1:2 > /dev/null
rm -rf e/n-64/seed-2/rate-* && echo garbage > e/n-64/seed-2/packing.xyz
status=0
"$bin" ensemble scene.ini --jobs 2 --quiet seeds=1:2 > fail.txt 2>&1 || status=$?
[ "$status" = 1 ] || { echo "ensemble: status $status with failed members, not 1" >&2; exit 1; }
[ "$(grep -c '^e/n-64/seed-2/rate-' e/failures.txt)" = 3 ] || {
    echo "ensemble: failures.txt does not list the 3 members of seed 2" >&2
    cat e/failures.txt >&2
    exit 1
}
grep -q '3 reduced, 3 failed or missing' fail.txt || {
    echo "ensemble: the reductions do not say how many members they used" >&2
    exit 1
}
echo "ensemble: --jobs 1, --jobs 2 and a SIGKILLed run resumed give the same bytes; 3 failed members listed, the other 3 reduced; --dry-run writes nothing"
