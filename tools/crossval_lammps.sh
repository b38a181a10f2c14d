#!/usr/bin/env bash
# make crossval-lammps: softdisk against stock LAMMPS through the bridge
# (softdisk export-lammps / import-lammps, docs/crossval.md), at N = 1024
# (CROSSVAL_N), for SS, SRF-CSF (f = 1e-2, flowing) and SRF-CPV with the harmonic potential
# and SS with the Hertzian one:
#   1. a steady state: 2000 Euler steps of softdisk from a FIRE packing;
#   2. one Euler step from it in both codes: the series rows of step 0
#      and step 1 (contact pressure tensor, f, vpar, strain) to 1e-12
#      relative, the positions after the step to 1e-15 L, and the contact
#      forces at them to 1e-9 of the largest force (why that much: the
#      forces of one configuration are fixed to about ulp(L) k / |F| =
#      7e-15 * 0.25 / 1e-5 ~ 2e-10 relative by the rounding of positions
#      near L = 57 over overlaps of 1e-4 r0; measured 1e-11 to 4e-10);
#   3. CROSSVAL_STEPS (5000) steps, sampled every 10: the means of every
#      series column both codes write, softdisk compare (|z| <= 3), and
#      the positions at the end to 1e-8 L (the two trajectories separate
#      only as fast as the chaos of a packing amplifies rounding: measured
#      1e-13 L after 5000 steps of SS, 1e-9 L after 20000);
#   4. what LAMMPS cannot run, measured in softdisk alone: Heun against
#      Euler over the same steps from the same state (SS and CPV).
# Prints the table (build/crossval-lammps/table.md; CROSSVAL_DOC=FILE puts
# it between the crossval-lammps markers of FILE) and exits 1 if a check
# fails. Installs Debian's lammps as root (else prints the apt-get line).
# Takes about a minute.
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=build/softdisk
OUT=${CROSSVAL_OUT:-build/crossval-lammps}
N=${CROSSVAL_N:-1024}
STEPS=${CROSSVAL_STEPS:-5000}
PRE=2000

SAY_AS=crossval-lammps
. tools/need_lammps.sh
BIN_ABS=$(cd "$(dirname "$BIN")" && pwd)/$(basename "$BIN")

rm -rf "$OUT"
mkdir -p "$OUT"
TABLE=$OUT/table.md
FAIL=0
T0=$(date +%s)

# row SCENE POT CHECK MEASURED TOLERANCE OK: one line of the table.
row() {
    local v=agree
    if [ "$6" = info ]; then
        v="(measured, not judged)"
    elif [ "$6" != 1 ]; then
        v=DISAGREE
        FAIL=1
    fi
    printf '| %s | %s | %s | %s | %s | %s |\n' "$1" "$2" "$3" "$4" "$5" "$v" >>"$TABLE"
}

# rowdiff A.csv B.csv STEP: the largest relative difference over the
# columns both series hold (not step, t) in their rows of STEP, and where:
# "value column".
rowdiff() {
    awk -F, -v S="$3" '
        FNR == 1 { f++; for (i = 1; i <= NF; i++) name[f, i] = $i; nf[f] = NF; next }
        $1 == S { for (i = 2; i <= nf[f]; i++) val[f, name[f, i]] = $i; got[f] = 1 }
        END {
            if (!got[1] || !got[2]) { print "nan no-row"; exit }
            m = 0; at = "-"
            for (i = 2; i <= nf[1]; i++) {
                c = name[1, i]
                if (c == "t[t0]" || !((2, c) in val)) continue
                a = val[1, c] + 0; b = val[2, c] + 0
                s = (a < 0 ? -a : a); t = (b < 0 ? -b : b); if (t > s) s = t
                d = a - b; if (d < 0) d = -d
                r = s > 0 ? d / s : 0
                if (r >= m) { m = r; at = c }
            }
            printf "%.3g %s\n", m, at
        }' "$1" "$2"
}

# largest OUTPUT: the "largest X" number of a compare row (states, forces).
largest() { awk '!/^#/ && /largest/ { for (i = 1; i <= NF; i++) if ($i == "largest") { print $(i + 1); exit } }'; }

# maxz OUTPUT: the largest |z| of a compare of series.
maxz() { awk '$0 !~ /^#/ { for (i = 1; i < NF; i++) if ($i == "z") { z = $(i + 1); if (z < 0) z = -z; if (z > m) m = z } } END { printf "%.3g\n", m }'; }

le() { awk -v a="$1" -v b="$2" 'BEGIN { exit !(a == a + 0 && a <= b) }'; }

# judge SCENE POT CHECK MEASURED TOLERANCE: a row, agreeing when
# MEASURED <= TOLERANCE.
judge() {
    local ok=0
    le "$4" "$5" && ok=1
    row "$1" "$2" "$3" "$4" "$5" $ok
}

# both DIR: LAMMPS and softdisk in an exported folder, then the import.
both() {
    (cd "$1" && lmp -in in.lmp -log log.lammps -screen none) ||
        die "lmp failed in $1 (see $1/log.lammps)"
    (cd "$1" && "$BIN_ABS" run softdisk.ini --quiet >softdisk.log 2>&1) ||
        die "softdisk run failed in $1 (see $1/softdisk.log)"
    "$BIN" import-lammps "$1" >/dev/null
}

printf '| scene | potential | check | measured | tolerance | verdict |\n|---|---|---|---|---|---|\n' >"$TABLE"

for pot in harmonic hertzian; do
    say "N = $N: FIRE packing, $pot, phi = 0.9, seed 1"
    "$BIN" init --n "$N" --phi 0.9 --potential "$pot" --seed 1 --quiet \
        -o "$OUT/packing-$pot.xyz" >/dev/null
done

for case in "ss gdot=1e-3 harmonic" "srf-csf f=1e-2 harmonic" \
    "srf-cpv vpar=1e-3 harmonic" "ss gdot=1e-3 hertzian"; do
    # shellcheck disable=SC2086
    set -- $case
    scene=$1 drive=$2 pot=$3
    d=$OUT/$scene-$pot
    mkdir -p "$d"
    say "$scene ($drive, $pot): $PRE softdisk steps to a steady state"
    printf 'scene = %s\n%s\ninit = %s\nintegrator = euler\ndt = 0.1\nsteps = %d\nsample_every = 100\ncheckpoint_every = 0\nout = %s\n' \
        "$scene" "$drive" "$OUT/packing-$pot.xyz" "$PRE" "$d/pre" >"$d/pre.ini"
    "$BIN" run "$d/pre.ini" --quiet >/dev/null 2>&1 || die "softdisk run $d/pre.ini failed"

    say "$scene ($pot): one Euler step in both codes"
    "$BIN" export-lammps "$d/pre/final.xyz" scene="$scene" "$drive" \
        integrator=euler steps=1 sample_every=1 out="$d/step" >/dev/null
    both "$d/step"
    for s in 0 1; do
        read -r v at < <(rowdiff "$d/step/lammps/series.csv" "$d/step/softdisk/series.csv" $s)
        judge "$scene" "$pot" "step $s: series row (largest: $at), relative" "$v" 1e-12
    done
    v=$("$BIN" compare "$d/step/lammps/final.xyz" "$d/step/softdisk/final.xyz" --tol-pos 1e-15 | grep 'max |r_B' | largest)
    L=$(awk 'NR == 2 { match($0, /Lattice="[^ ]*/); print substr($0, RSTART + 9, RLENGTH - 9) }' "$d/step/initial.xyz")
    rel=$(awk -v a="$v" -v l="$L" 'BEGIN { printf "%.3g", a / l }')
    judge "$scene" "$pot" "step 1: positions, max distance / L" "$rel" 1e-15
    "$BIN" eval "$d/step/softdisk/final.xyz" --forces "$d/step/softdisk/forces.csv" >/dev/null
    v=$("$BIN" compare "$d/step/lammps/forces.csv" "$d/step/softdisk/forces.csv" --tol-rel 1e-9 | largest)
    judge "$scene" "$pot" "step 1: contact forces, max difference / max F" "$v" 1e-9

    say "$scene ($pot): $STEPS Euler steps in both codes"
    "$BIN" export-lammps "$d/pre/final.xyz" scene="$scene" "$drive" \
        integrator=euler steps="$STEPS" sample_every=10 out="$d/run" >/dev/null
    both "$d/run"
    "$BIN" compare "$d/run/lammps/series.csv" "$d/run/softdisk/series.csv" >"$d/run/compare.txt" && ok=1 || ok=0
    row "$scene" "$pot" "$STEPS steps: series means (softdisk compare), max abs(z)" "$(maxz <"$d/run/compare.txt")" "3" $ok
    v=$("$BIN" compare "$d/run/lammps/final.xyz" "$d/run/softdisk/final.xyz" | grep 'max |r_B' | largest || true)
    rel=$(awk -v a="$v" -v l="$L" 'BEGIN { printf "%.3g", a / l }')
    judge "$scene" "$pot" "$STEPS steps: positions, max distance / L" "$rel" 1e-8
done

# What LAMMPS cannot run: Heun moves the results by this much at dt = 0.1.
for case in "ss gdot=1e-3" "srf-cpv vpar=1e-3"; do
    # shellcheck disable=SC2086
    set -- $case
    d=$OUT/$1-harmonic
    for integ in euler heun; do
        printf 'scene = %s\n%s\ninit = %s\nintegrator = %s\ndt = 0.1\nsteps = %d\nsample_every = 10\ncheckpoint_every = 0\nout = %s\n' \
            "$1" "$2" "$d/pre/final.xyz" "$integ" "$STEPS" "$d/$integ" >"$d/$integ.ini"
        "$BIN" run "$d/$integ.ini" --quiet >/dev/null 2>&1 || die "softdisk run $d/$integ.ini failed"
    done
    "$BIN" compare "$d/euler" "$d/heun" >"$d/heun-euler.txt" || true
    v=$(awk '$1 == "sigma[eps/r0^2]" || $1 == "f[eps/r0]" { printf "%s: Heun - Euler = %s (z %s)", $1, $6, $8; exit }' "$d/heun-euler.txt")
    row "$1" harmonic "softdisk alone: Heun against Euler, $STEPS steps, dt = 0.1" "$v" "-" info
done

{
    echo
    echo "LAMMPS $LMP_VERSION, softdisk $("$BIN" --version | head -n 1), N = $N, $(($(date +%s) - T0)) s wall."
} >>"$TABLE"
cat "$TABLE"
# CROSSVAL_DOC=docs/crossval.md: the table between its markers.
if [ -n "${CROSSVAL_DOC:-}" ]; then
    commit=$(git rev-parse --short HEAD 2>/dev/null || echo unknown)
    awk -v t="$TABLE" -v c="$commit" '
        /<!-- crossval-lammps:begin -->/ { print; print "Generated by `make crossval-lammps CROSSVAL_DOC=docs/crossval.md` at commit " c ".\n"
            while ((getline l < t) > 0) print l; skip = 1; next }
        /<!-- crossval-lammps:end -->/ { skip = 0 }
        !skip' "$CROSSVAL_DOC" >"$CROSSVAL_DOC.tmp" && mv "$CROSSVAL_DOC.tmp" "$CROSSVAL_DOC"
    say "table written into $CROSSVAL_DOC"
fi
[ "$FAIL" = 0 ] || die "a check failed (the table above; files in $OUT)"
say "every check agrees"
