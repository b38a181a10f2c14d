#!/bin/sh
# Short runs of each command under valgrind memcheck: no errors, no leaks.
set -eu
bin=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
vg="valgrind --quiet --error-exitcode=3 --leak-check=full --errors-for-leak-kinds=definite,indirect,possible"
$vg "$bin" init --n 64 --phi 0.9 --potential harmonic --seed 3 --quiet \
    -o "$dir/p.xyz" >/dev/null
$vg "$bin" eval "$dir/p.xyz" --offset 1.5 --forces "$dir/f.csv" >/dev/null
# An error path must not leak either.
if $vg "$bin" eval "$dir/missing.xyz" >/dev/null 2>&1; then
    echo "valgrind.sh: eval of a missing file succeeded" >&2
    exit 1
fi
printf "scene = ss\nn = 64\nsteps = 50\ncheckpoint_every = 20\nout = %s/run\n" "$dir" >"$dir/s.ini"
$vg "$bin" run "$dir/s.ini" --quiet >/dev/null
$vg "$bin" run --resume "$dir/run" --quiet >/dev/null
# A failing start (an SRF scene from a sheared state) must not leak.
printf "scene = srf-csf\nf = 0.01\nsteps = 5\ninit = %s/run/final.xyz\nout = %s/bad\n" "$dir" "$dir" >"$dir/b.ini"
if $vg "$bin" run "$dir/b.ini" --quiet >/dev/null 2>"$dir/b.err"; then
    echo "valgrind.sh: an SRF run from a sheared state succeeded" >&2
    exit 1
fi
if grep -q "definitely lost\|ERROR SUMMARY: [1-9]" "$dir/b.err"; then
    cat "$dir/b.err" >&2
    exit 1
fi
# fc-sweep with its time limits and state files, then from one of them.
printf "scene = srf-csf\nn = 64\nphi = 0.925\nseed = 2\ntime = 20\ndf = 1e-3\nstop_speed = 1e-5\nout = %s/sweep\n" "$dir" >"$dir/w.ini"
$vg "$bin" fc-sweep "$dir/w.ini" --quiet >/dev/null
# From a state file, which gives N and phi: the file names neither.
printf "scene = srf-csf\nseed = 2\ntime = 20\ndf = 1e-3\nstop_speed = 1e-5\n" >"$dir/w2.ini"
$vg "$bin" fc-sweep "$dir/w2.ini" init="$dir/sweep/states/N64-seed2-f0.001.xyz" \
    out="$dir/sweep2" --quiet >/dev/null
echo "valgrind: init, eval, run, resume, a failing run and fc-sweep clean (no errors, no leaks)"
