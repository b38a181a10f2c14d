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
echo "valgrind: init, eval, run and resume clean (no errors, no leaks)"
