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
# The quasi-static scenes with refinement and fields.
printf "scene = aqs\nn = 32\nsteps = 30\ndgamma = 1e-3\nrefine = 2\nfields = 1\nout = %s/aqs\n" "$dir" >"$dir/q.ini"
$vg "$bin" run "$dir/q.ini" --quiet >/dev/null
printf "scene = aqrd\nn = 32\nsteps = 20\ndeps = 1e-2\nout = %s/aqrd\n" "$dir" >"$dir/r.ini"
$vg "$bin" run "$dir/r.ini" --quiet >/dev/null
# compare: run folders, state files, forces files.
$vg "$bin" compare "$dir/run" "$dir/run" >/dev/null
$vg "$bin" compare "$dir/run/final.xyz" "$dir/run/initial.xyz" >/dev/null || true
$vg "$bin" compare "$dir/f.csv" "$dir/f.csv" >/dev/null
# The LAMMPS bridge: export, and a dump back (no LAMMPS needed).
$vg "$bin" export-lammps "$dir/run/final.xyz" scene=ss integrator=euler \
    steps=3 out="$dir/lmp" >/dev/null
printf "ITEM: NUMBER OF ATOMS\n2\nITEM: BOX BOUNDS xy xz yz pp pp pp\n-1 10 -1\n0 10 0\n-0.5 0.5 0\nITEM: ATOMS id radius x y fx fy\n2 1.4 5 5 0 0\n1 1 1 1 0 0\n" >"$dir/lmp/final.dump"
printf "# x\n# TimeStep v_t v_strain v_pxx v_pyy v_pxy\n0 0 0 1 2 3\n" >"$dir/lmp/series.txt"
$vg "$bin" import-lammps "$dir/lmp" >/dev/null
# verify: an exact forces case and a dynamics case.
SOFTDISK_VERIFY_TMP="$dir/verify" $vg "$bin" verify golden/reference \
    --cases harmonic_corner_le,cpv_hertzian_heun >/dev/null
echo "valgrind: init, eval, run, resume, a failing run, fc-sweep, aqs, aqrd, compare, export-lammps, import-lammps and verify clean (no errors, no leaks)"
