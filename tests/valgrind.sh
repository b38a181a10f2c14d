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
echo "valgrind: init and eval clean (no errors, no leaks)"
