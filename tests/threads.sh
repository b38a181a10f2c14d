#!/bin/sh
# make check-threads: the same run with OMP_NUM_THREADS = 1, 2 and 4 (and
# reordering never, or at every rebuild) must write the same bytes.
# N = 4096 so that every parallel path uses more than one thread.
# Usage: tests/threads.sh BUILD/softdisk
set -eu
bin=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
"$bin" init --n 4096 --phi 0.9 --potential harmonic --seed 3 --quiet \
    -o "$dir/p.xyz" >/dev/null
printf 'potential = harmonic\n' >"$dir/base.ini"
for scene in ss srf-cpv; do
    case $scene in
    ss) rate=gdot=0.01 ;;
    *) rate=vpar=0.01 ;;
    esac
    for t in 1 2 4; do
        for r in 0 1; do
            OMP_NUM_THREADS=$t "$bin" run "$dir/base.ini" --quiet scene=$scene \
                init="$dir/p.xyz" "$rate" steps=400 \
                sample_every=10 checkpoint_every=150 reorder_every=$r \
                out="$dir/$scene-$t-$r" >/dev/null
            for f in series.csv final.xyz summary.txt; do
                cmp -s "$dir/$scene-1-0/$f" "$dir/$scene-$t-$r/$f" || {
                    echo "check-threads: $scene $f differs with" \
                        "OMP_NUM_THREADS=$t reorder_every=$r" >&2
                    exit 1
                }
            done
        done
    done
    echo "check-threads: $scene, N = 4096: OMP_NUM_THREADS 1, 2, 4 and" \
        "reorder_every 0, 1 give the same series.csv, final.xyz, summary.txt"
done
