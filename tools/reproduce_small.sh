#!/usr/bin/env bash
# The body of `make reproduce-small` (docs/rheology.md): the paper's flow
# curves, correlation lengths and times at the sizes this machine affords.
#
#   tools/reproduce_small.sh   (BIN=build/softdisk POWFIT=build/tools/powfit
#                               OUT=build/reproduce-small DOC=docs/rheology.md)
#
# 1. `softdisk flowcurve` of docs/examples/reproduce-ss.ini (SS, harmonic,
#    phi = 0.90) and of docs/examples/reproduce-srf-cpv.ini (SRF at constant
#    parallel velocity, harmonic, phi = 0.925) into OUT/ss and OUT/srf-cpv,
#    JOBS processes at a time (default 2). SS_ARGS and SRF_ARGS (key=value
#    words) override the files, e.g. for a quick trial of the pipeline:
#      SS_ARGS="n=1024" SRF_ARGS="n=1024" OUT=/tmp/r DOC=/tmp/r/rheology.md
#    Then the shear-reversal scan of docs/examples/reproduce-reversal.ini
#    (one `softdisk run` per value in its `rates` key, REV_ARGS override)
#    into OUT/reversal: t* against gdot by the paper's second method.
# 2. `softdisk corr` of every rate folder (G2(r), xi, G2(t), t*), then the
#    snapshots are removed (KEEP_SNAPSHOTS=1 keeps them; at N = 65536 they
#    take about 0.8 GB per rate).
# 3. Power laws (tools/powfit.c, sd_fit_pow) of xi and t* against the rate
#    (gdot for SS, gdot_R for SRF) and of xi against s - s_c with s_c from
#    the Herschel-Bulkley fit; the largest p/p0 of every SRF run (SPEC 10:
#    no phase separation while p/p0 < 1.05).
# 4. The plots into DOCDIR (default docs/rheology/) and DOC, written under a
#    temporary name and renamed.
#
# Every step is skipped when its output is there: a rerun after an
# interruption resumes the unfinished runs (bit for bit) and redoes only
# what is missing; a finished rerun rewrites DOC from the same numbers.
set -euo pipefail

BIN=${BIN:-build/softdisk}
POWFIT=${POWFIT:-build/tools/powfit}
OUT=${OUT:-build/reproduce-small}
DOC=${DOC:-docs/rheology.md}
DOCDIR=${DOCDIR:-$(dirname "$DOC")/rheology}
JOBS=${JOBS:-2}
SS_INI=${SS_INI:-docs/examples/reproduce-ss.ini}
SRF_INI=${SRF_INI:-docs/examples/reproduce-srf-cpv.ini}
REV_INI=${REV_INI:-docs/examples/reproduce-reversal.ini}
SS_ARGS=${SS_ARGS:-}
SRF_ARGS=${SRF_ARGS:-}
REV_ARGS=${REV_ARGS:-}
KEEP_SNAPSHOTS=${KEEP_SNAPSHOTS:-0}

# JOBS runs side by side, one thread each: two OpenMP threads per run on
# a machine whose cores are all busy wait at every barrier for a thread
# that is not running (6x slower measured at N = 16384 on 2 cores).
export OMP_NUM_THREADS=1

die() { echo "reproduce-small: $*" >&2; exit 1; }
say() { echo "reproduce-small: $*" >&2; }
[ -x "$BIN" ] || die "no $BIN (run make first)"
[ -x "$POWFIT" ] || die "no $POWFIT (make $POWFIT)"
command -v gnuplot >/dev/null || die "no gnuplot (scripts/ensure-deps.sh gnuplot-nox)"
mkdir -p "$OUT" "$DOCDIR"

# param FILE KEY: the value of KEY in a params.ini, numbers as %g.
param() {
    awk -F' = ' -v k="$2" '$1 == k { sub(/ *#.*/, "", $2); v = $2
        if (v ~ /^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$/) printf "%g\n", v; else print v; exit }' "$1"
}

# --- 1. flow curves -------------------------------------------------------
# flowcurve NAME INI ARGS: runs (or resumes) the flow curve into OUT/NAME;
# the wall time of the last invocation that ran anything is kept in
# OUT/NAME.wall (seconds), its log in OUT/NAME.log.
flowcurve() {
    local name=$1 ini=$2 args=$3 t0 t1 log
    log=$OUT/$name.log
    say "$name: softdisk flowcurve $ini $args --jobs $JOBS (log $log)"
    t0=$(date +%s)
    # shellcheck disable=SC2086
    "$BIN" flowcurve "$ini" out="$OUT/$name" $args --jobs "$JOBS" \
        > "$log.tmp" 2> >(tee "$log.err" >&2) ||
        die "$name: softdisk flowcurve failed (see $log.err)"
    t1=$(date +%s)
    mv "$log.tmp" "$log"
    if ! grep -q '^rates [0-9]* (0 run, 0 resumed' "$log"; then
        echo $((t1 - t0)) > "$OUT/$name.wall"
    fi
    cat "$log" >&2
}
flowcurve ss "$SS_INI" "$SS_ARGS"
flowcurve srf-cpv "$SRF_INI" "$SRF_ARGS"

# spawn CMD...: run CMD in the background once fewer than JOBS are running;
# drain: wait for all of them, failing if one failed.
spawn() {
    while [ "$(jobs -rp | wc -l)" -ge "$JOBS" ]; do wait -n || die "a run failed"; done
    "$@" &
}
drain() {
    while [ "$(jobs -rp | wc -l)" -gt 0 ]; do wait -n || die "a run failed"; done
    wait || die "a run failed"
}

# --- 1b. shear reversal ---------------------------------------------------------
# One `softdisk run` of REV_INI per rate of its `rates` key (REV_ARGS
# override; JOBS at a time) into OUT/reversal/rate-R; a folder with
# summary.txt is done, one without is resumed or, failing that, redone.
rev_one() {
    local rate=$1 dir=$OUT/reversal/rate-$1
    if [ -s "$dir/summary.txt" ]; then return 0; fi
    if [ -d "$dir" ] && "$BIN" run --resume "$dir" --quiet > "$dir.log" 2> "$dir.err"; then
        return 0
    fi
    # shellcheck disable=SC2086
    "$BIN" run "$REV_INI" gdot="$rate" out="$dir" $REV_ARGS --force --quiet \
        > "$dir.log" 2> "$dir.err" || die "reversal run $dir failed: $(cat "$dir.err")"
}
mkdir -p "$OUT/reversal"
rev_rates=$(param "$REV_INI" rates)
for w in $REV_ARGS; do case $w in rates=*) rev_rates=${w#rates=} ;; esac; done
REV_ARGS=$(for w in $REV_ARGS; do case $w in rates=*) ;; *) printf '%s ' "$w" ;; esac; done)
say "reversal: softdisk run $REV_INI $REV_ARGS at gdot = $rev_rates"
t0=$(date +%s)
ran=0
for rate in ${rev_rates//,/ }; do
    [ -s "$OUT/reversal/rate-$rate/summary.txt" ] || ran=1
    spawn rev_one "$rate"
done
drain
[ "$ran" = 0 ] || echo $(( $(date +%s) - t0 )) > "$OUT/reversal.wall"
for rate in ${rev_rates//,/ }; do
    f=$OUT/reversal/rate-$rate/summary.txt
    [ -s "$f" ] || die "reversal run of gdot = $rate left no $f"
    awk -v r="$rate" '$1 == "t_star[t0]" { print r, $2, $3, $4 }' "$f"
done > "$OUT/reversal/tstar.tsv"

# --- 2. correlations --------------------------------------------------------
for dir in "$OUT"/ss/rate-* "$OUT"/srf-cpv/rate-*; do
    if [ ! -s "$dir/corr.txt" ] || { [ -d "$dir/snapshots" ] &&
        [ "$dir/snapshots" -nt "$dir/corr.txt" ]; }; then
        [ -d "$dir/snapshots" ] ||
            die "$dir: no snapshots and no corr.txt (set snapshot_spacing)"
        say "softdisk corr $dir"
        "$BIN" corr "$dir" > /dev/null || die "softdisk corr $dir failed"
    fi
    if [ "$KEEP_SNAPSHOTS" != 1 ] && [ -d "$dir/snapshots" ]; then
        rm -rf "$dir/snapshots"
    fi
done

# --- 2b. fine runs for G2(t) -------------------------------------------------
# t* is a fraction of the snapshot spacing of the flow-curve runs at the
# slow rates, so G2(t) comes from short runs continuing each rate's final
# state with snapshots FINE_SS_ARGS / FINE_SRF_ARGS apart (in the run
# length unit, a window of 200 spacings), analysed with a small rmax (only
# G2(t) is wanted from them). OUT/NAME-fine/rate-R.
FINE_SS_ARGS=${FINE_SS_ARGS:-strain=0.3 snapshot_spacing=0.0015 sample_every=2}
FINE_SRF_ARGS=${FINE_SRF_ARGS:-travel=0.094 snapshot_spacing=0.00047 sample_every=5}
fine_one() {
    local src=$1 dir=$2 args=$3
    if [ -s "$dir/corr.txt" ]; then return 0; fi
    # shellcheck disable=SC2086
    "$BIN" run "$src/params.ini" init="$src/final.xyz" out="$dir" transient=0 \
        checkpoint_every=0 $args --force --quiet > "$dir.log" 2> "$dir.err" ||
        die "fine run $dir failed: $(cat "$dir.err")"
    "$BIN" corr "$dir" --rmax 2 > "$dir.corr.log" 2>> "$dir.err" ||
        die "softdisk corr $dir failed: $(cat "$dir.err")"
    if [ "$KEEP_SNAPSHOTS" != 1 ]; then rm -rf "$dir/snapshots"; fi
}
t0=$(date +%s)
ran=0
for name in ss srf-cpv; do
    mkdir -p "$OUT/$name-fine"
    case $name in ss) args=$FINE_SS_ARGS ;; *) args=$FINE_SRF_ARGS ;; esac
    for src in "$OUT/$name"/rate-*; do
        dir=$OUT/$name-fine/${src##*/}
        [ -s "$dir/corr.txt" ] && continue
        ran=1
        say "fine run for G2(t): $dir"
        spawn fine_one "$src" "$dir" "$args"
    done
done
drain
[ "$ran" = 0 ] || echo $(( $(date +%s) - t0 )) > "$OUT/fine.wall"

# --- 3. tables and power laws -----------------------------------------------
# key FILE NAME: the number after "NAME " in a name-value file (fit.txt,
# corr.txt, summary.txt), or "nan" (no such line, or "NAME none (why)").
key() { awk -v k="$2" '$1 == k && $2 ~ /^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$/ { print $2; f = 1; exit }
                       END { if (!f) print "nan" }' "$1"; }
# err FILE NAME: the first error "+- E" on NAME's line, or "nan".
err() { awk -v k="$2" '$1 == k && $3 == "+-" { print $4; f = 1; exit } END { if (!f) print "nan" }' "$1"; }

# table NAME: OUT/NAME/rates.tsv, one line per rate:
# rate s s_err x rms rms_err xi xi_err ts1e ts1e_err tsfit tsfit_err pmax
# ts1e_flow ts1e_flow_err dt_fine dt_flow
# (x: gdot for SS, gdot_R for SRF; xi from the flow-curve run, t* from the
# fine run, ts1e_flow from the flow-curve run's snapshots; dt_*: snapshot
# spacings in t0; pmax: largest p/p0 over the flow-curve run, SRF)
table() {
    local name=$1 csv=$OUT/$1/flowcurve.csv
    awk -F, -v name="$name" '!/^#/ && !/^[a-z]/ {
        if (name == "ss") print $1, $2, $3, $1, $5, $6;
        else print $1, $2, $3, $5, $7, $8 }' "$csv" |
    while read -r rate s se x rms rmse; do
        dir=$OUT/$name/rate-$(printf '%.10g' "$rate")
        c=$dir/corr.txt
        cf=$OUT/$name-fine/${dir##*/}/corr.txt
        pmax=$(awk -F, 'NR == 1 { for (i = 1; i <= NF; i++) if ($i == "p_over_p0") c = i; next }
                        c && $c > m { m = $c } END { if (c) printf "%.4f", m; else print "nan" }' \
               "$dir/series.csv")
        echo "$rate $s $se $x $rms $rmse $(key "$c" xi) $(err "$c" xi)" \
             "$(key "$cf" tstar_1e) $(err "$cf" tstar_1e)" \
             "$(key "$cf" tstar_fit) $(err "$cf" tstar_fit) $pmax" \
             "$(key "$c" tstar_1e) $(err "$c" tstar_1e)" \
             "$(awk -F, '!/^#/ && !/^t/ && NR > 3 && !d { d = $1 } END { print d ? d : "nan" }' "${cf%corr.txt}corr_t.csv")" \
             "$(awk -F, '!/^#/ && !/^t/ && NR > 3 && !d { d = $1 } END { print d ? d : "nan" }' "$dir/corr_t.csv")"
    done > "$OUT/$name/rates.tsv"
}
table ss
table srf-cpv

# pow NAME XCOL YCOL ECOL LABEL [SC]: power law of column YCOL against
# column XCOL (minus SC when given) of rates.tsv, written to
# OUT/NAME/pow-LABEL.txt as "b b_err A A_err chi2 dof n" or "failed WHY".
pow() {
    local name=$1 xc=$2 yc=$3 ec=$4 label=$5 sc=${6:-0} f
    f=$OUT/$name/pow-$label
    awk -v xc="$xc" -v yc="$yc" -v ec="$ec" -v sc="$sc" \
        '$yc != "nan" && $ec != "nan" && $ec > 0 && $xc - sc > 0 {
             print $xc - sc, $yc, $ec }' "$OUT/$name/rates.tsv" > "$f.dat"
    if ! "$POWFIT" "$f.dat" > "$f.txt" 2> "$f.err"; then
        echo "failed $(tr '\n' ' ' < "$f.err")" > "$f.txt"
    fi
}
for name in ss srf-cpv; do
    case $name in ss) sc=$(key "$OUT/ss/fit.txt" hb_sigma_c) ;;
                  *) sc=$(key "$OUT/$name/fit.txt" hb_f_c) ;; esac
    pow "$name" 4 7 8 xi
    pow "$name" 4 9 10 tstar_1e
    pow "$name" 4 11 12 tstar_fit
    if [ "$sc" != nan ]; then pow "$name" 2 7 8 xi_stress "$sc"; else
        echo "failed no Herschel-Bulkley fit" > "$OUT/$name/pow-xi_stress.txt"; fi
done

# hbwin NAME FIRST LAST: the HB fit of rates FIRST..LAST (1-based, in
# rate order) of rates.tsv: the same fit as softdisk flowcurve's
# (powfit --hb), to see how beta moves with the window of rates.
hbwin() {
    local f=$OUT/$1/hb-$2-$3
    awk -v a="$2" -v b="$3" 'NR >= a && NR <= b { print $4, $2, $3 }' "$OUT/$1/rates.tsv" > "$f.dat"
    if ! "$POWFIT" --hb "$f.dat" > "$f.txt" 2> "$f.err"; then
        echo "failed $(tr '\n' ' ' < "$f.err")" > "$f.txt"
    fi
}
for name in ss srf-cpv; do
    n=$(wc -l < "$OUT/$name/rates.tsv")
    hbwin "$name" 1 "$n"
    if [ "$n" -ge 6 ]; then
        hbwin "$name" 1 $((n - 1)); hbwin "$name" 1 $((n - 2)); hbwin "$name" 3 "$n"
    fi
done

awk '$2 > 0 && $3 > 0 { print $1, $2, $3 }' "$OUT/reversal/tstar.tsv" > "$OUT/reversal/pow-tstar.dat"
if ! "$POWFIT" "$OUT/reversal/pow-tstar.dat" > "$OUT/reversal/pow-tstar.txt" 2> "$OUT/reversal/pow-tstar.err"; then
    echo "failed $(tr '\n' ' ' < "$OUT/reversal/pow-tstar.err")" > "$OUT/reversal/pow-tstar.txt"
fi

# --- 4. plots ----------------------------------------------------------------
for name in ss srf-cpv; do
    for p in flowcurve hb; do
        [ -s "$OUT/$name/$p.png" ] && cp "$OUT/$name/$p.png" "$DOCDIR/$name-$p.png.tmp" &&
            mv "$DOCDIR/$name-$p.png.tmp" "$DOCDIR/$name-$p.png"
    done
done
# G2(r) and G2(t) of every rate of a scene in one plot each; t scaled by the
# rate (strain for SS, equivalent strain gdot_R t for SRF) so curves that
# collapse share one lifetime in strain.
# curves NAME DIR FILE USING: a gnuplot plot command with one curve per
# rate of NAME, FILE of each rate folder under OUT/DIR, USING with @X
# standing for the rate x.
curves() {
    local sep="" rate x d
    printf "plot "
    while read -r rate _ _ x _; do
        d=$OUT/$2/rate-$(printf '%.10g' "$rate")
        printf "%s'%s' skip 2 using %s with linespoints title '%.3g'" \
               "$sep" "$d/$3" "${4//@X/$x}" "$x"
        sep=", "
    done < "$OUT/$1/rates.tsv"
    echo
}
gp=$OUT/rheology.gp
{
    echo "set terminal pngcairo size 1200,900 font ',11'"
    echo "set datafile separator ','"
    echo "set key top right"
    for name in ss srf-cpv; do
        case $name in ss) lab='SS, rate gdot'; xl='gdot t';;
                      *) lab='SRF-CPV, rate gdot_R'; xl='gdot_R t';; esac
        echo "set output '$DOCDIR/$name-corr.png.tmp'"
        echo "set multiplot layout 1,2 title '$lab: G2(r) of the flow-curve runs, G2(t) of the fine runs'"
        echo "set xlabel 'r [r0]'; set ylabel 'G2(r)'; set logscale y; set yrange [0.01:1.2]; set xrange [0:12]"
        curves "$name" "$name" corr_r.csv '1:($2 > 0 ? $2 : NaN)'
        echo "set xlabel '$xl (strain)'; set ylabel 'G2(t)'; unset logscale y; set yrange [-0.1:1.05]; set xrange [0:0.4]"
        curves "$name" "$name-fine" corr_t.csv '($1*@X):2'
        echo "unset multiplot"
        echo "unset xrange; unset yrange"
    done
    echo "set datafile separator whitespace"
    echo "set output '$DOCDIR/lengths-times.png.tmp'"
    echo "set multiplot layout 1,2 title 'Correlation length and time against the rate (gdot for SS, gdot_R for SRF-CPV)'"
    echo "set logscale xy; set xlabel 'rate [1/t0]'; set key top right"
    echo "set ylabel 'xi [r0]'"
    echo "plot '$OUT/ss/rates.tsv' using 4:7:8 with yerrorbars pt 7 title 'SS', '$OUT/srf-cpv/rates.tsv' using 4:7:8 with yerrorbars pt 5 title 'SRF-CPV'"
    echo "set ylabel 't* [t0]'"
    echo "plot '$OUT/ss/rates.tsv' using 4:9:10 with yerrorbars pt 7 title 'SS, G2(t) = 1/e', '$OUT/srf-cpv/rates.tsv' using 4:9:10 with yerrorbars pt 5 title 'SRF-CPV, G2(t) = 1/e', '$OUT/reversal/tstar.tsv' using 1:(\$2 > 0 ? \$2 : NaN):3 with yerrorbars pt 9 title 'SS, shear reversal', 0.1/x dt 2 title '0.1/rate'"
    echo "unset multiplot"
} > "$gp"
gnuplot "$gp" || die "gnuplot $gp failed"
for f in ss-corr srf-cpv-corr lengths-times; do
    mv "$DOCDIR/$f.png.tmp" "$DOCDIR/$f.png"
done

# --- 5. the document -----------------------------------------------------------
pm() { # "v +- e" of a fit.txt or pow line, %.3g
    printf '%.3g ± %.2g' "$1" "$2"
}
powcell() { # pow-LABEL.txt as "b ± err (χ²/dof c/d)"
    local f=$OUT/$1/pow-$2.txt
    if [ "$(cut -d' ' -f1 "$f")" = failed ]; then echo "no fit: $(cut -d' ' -f2- "$f")"; return; fi
    read -r b be _ _ c2 dof _ < "$f"
    printf '%.3g ± %.2g (χ²/dof = %.3g/%s)' "$b" "$be" "$c2" "$dof"
}
negpow() { # the exponent of pow-LABEL.txt with its sign flipped: y ~ x^-b
    local f=$OUT/$1/pow-$2.txt
    if [ "$(cut -d' ' -f1 "$f")" = failed ]; then echo "no fit"; return; fi
    read -r b be _ _ c2 dof _ < "$f"
    printf '%.3g ± %.2g (χ²/dof = %.3g/%s)' "$(awk -v b="$b" 'BEGIN { print -b }')" "$be" "$c2" "$dof"
}
hbcell() { # NAME KEY: "v ± cov (boot)" from fit.txt
    local f=$OUT/$1/fit.txt
    awk -v k="$2" '$1 == k { printf "%.3g ± %.2g (bootstrap ± %.2g)", $2, $4, $7; f = 1 }
                   END { if (!f) print "no fit" }' "$f"
}
hbtable() { # the window fits of both scenes
    local name n f lo hi
    echo "| scene | rates used | β | σ_c or f_c | χ²/dof |"
    echo "|---|---|---|---|---|"
    for name in ss srf-cpv; do
        n=$(wc -l < "$OUT/$name/rates.tsv")
        for f in "$OUT/$name"/hb-*.txt; do
            lo=${f##*/hb-}; hi=${lo#*-}; hi=${hi%.txt}; lo=${lo%%-*}
            if [ "$(cut -d' ' -f1 "$f")" = failed ]; then
                echo "| $name | $lo–$hi of $n | no fit: $(cut -d' ' -f2- "$f") | | |"
                continue
            fi
            awk -v name="$name" -v lo="$lo" -v hi="$hi" -v n="$n" -v r="$OUT/$name/rates.tsv" '
                BEGIN { while ((getline l < r) > 0) { k++; split(l, a, " "); x[k] = a[4] } }
                { printf "| %s | %d–%d of %d (%.3g … %.3g) | %.3g ± %.2g (bootstrap ± %.2g) | %.4g ± %.2g | %.3g/%d |\n",
                  name, lo, hi, n, x[lo], x[hi], $1, $2, $3, $4, $5, $7, $8 }' "$f"
        done | sort -t'|' -k3,3
    done
}
wall() { [ -s "$OUT/$1.wall" ] && awk '{ printf "%.1f min", $1 / 60 }' "$OUT/$1.wall" || echo "unknown"; }
rowtable() { # NAME: the per-rate table
    local name=$1
    if [ "$name" = ss ]; then
        echo "| γ̇ [1/t0] | σ [ε/r0²] | rms δv [r0/t0] | ξ [r0] | t* 1/e [t0] | t* fit [t0] | t*·γ̇ | snapshots every [t0] | flow run: t* 1/e [t0], snapshots every [t0] |"
        echo "|---|---|---|---|---|---|---|---|---|"
        awk '{ printf "| %.4g | %.5g ± %.2g | %.4g ± %.2g | %.3g ± %.2g | %.4g ± %.2g | %.4g ± %.2g | %.3g | %.4g | %.4g ± %.2g, %.4g |\n",
                 $1, $2, $3, $5, $6, $7, $8, $9, $10, $11, $12, $9 * $4, $16, $14, $15, $17 }' "$OUT/$name/rates.tsv"
    else
        echo "| v∥ [r0/t0] | γ̇^R [1/t0] | f [ε/r0] | rms δv [r0/t0] | ξ [r0] | t* 1/e [t0] | t* fit [t0] | t*·γ̇^R | snapshots every [t0] | flow run: t* 1/e [t0], snapshots every [t0] | max p/p0 |"
        echo "|---|---|---|---|---|---|---|---|---|---|---|"
        awk '{ printf "| %.4g | %.4g | %.5g ± %.2g | %.4g ± %.2g | %.3g ± %.2g | %.4g ± %.2g | %.4g ± %.2g | %.3g | %.4g | %.4g ± %.2g, %.4g | %s |\n",
                 $1, $4, $2, $3, $5, $6, $7, $8, $9, $10, $11, $12, $9 * $4, $16, $14, $15, $17, $13 }' "$OUT/$name/rates.tsv"
    fi | sed 's/nan ± nan/–/g'
}
ssf=$OUT/ss/params.ini
revf=$OUT/reversal/rate-${rev_rates%%,*}/params.ini
rev_n=$(param "$revf" n)
srff=$OUT/srf-cpv/params.ini
ss_n=$(param "$ssf" n); srf_n=$(param "$srff" n)
ss_strain=$(param "$ssf" strain); ss_tr=$(param "$ssf" transient)
srf_travel=$(param "$srff" travel); srf_tr=$(param "$srff" transient)
ss_rates=$(wc -l < "$OUT/ss/rates.tsv"); srf_rates=$(wc -l < "$OUT/srf-cpv/rates.tsv")
srf_over=$(awk '$13 != "nan" && $13 >= 1.05' "$OUT/srf-cpv/rates.tsv" | wc -l)
# equivalent strain per unit travel, 2 sqrt(N)/L = gdot_R / vpar
srf_k=$(awk 'NR == 1 { print $4 / $1 }' "$OUT/srf-cpv/rates.tsv")
ts_ss_lo=$(awk 'NR == 1 { printf "%.2g", $9 * $4 }' "$OUT/ss/rates.tsv")
ts_srf_lo=$(awk 'NR == 1 { printf "%.2g", $9 * $4 }' "$OUT/srf-cpv/rates.tsv")
scales=$(sed -n 's/^# scales of the packing: //p' "$OUT/ss/flowcurve.csv")
p0_srf=$(sed -n 's/^# scales of the packing: p0 \([^ ]*\).*/\1/p' "$OUT/srf-cpv/flowcurve.csv")
fc=$(key "$OUT/srf-cpv/fit.txt" hb_f_c)

tmp=$DOC.tmp
{
cat <<EOF
# Rheology at the sizes of one small machine (\`make reproduce-small\`)

Generated by \`make reproduce-small\` (tools/reproduce_small.sh) from the
parameter files \`docs/examples/reproduce-ss.ini\` and
\`docs/examples/reproduce-srf-cpv.ini\` (and \`reproduce-reversal.ini\`);
every number in the tables is read from the run folders under \`$OUT\`
by that script, nothing is typed in (the closing prose was written after
reading them). The
commands behind it: \`softdisk flowcurve\` (docs/flowcurve.md: one FIRE
packing, one run per rate, Herschel–Bulkley fit, docs/fit.md),
\`softdisk corr\` on every rate (docs/corr.md: G2(r), ξ, G2(t), t*) and the
power-law fits of tools/powfit.c (sd_fit_pow). Code units: r0, ε, t0.

| | SS | SRF-CPV |
|---|---|---|
| potential, φ | harmonic, $(param "$ssf" phi) | harmonic, $(param "$srff" phi) |
| N | $ss_n | $srf_n |
| rates | $ss_rates values of γ̇, $(awk 'NR == 1 { a = $1 } { b = $1 } END { printf "%.3g … %.3g", a, b }' "$OUT/ss/rates.tsv") | $srf_rates values of v∥, $(awk 'NR == 1 { a = $1 } { b = $1 } END { printf "%.3g … %.3g", a, b }' "$OUT/srf-cpv/rates.tsv") (γ̇^R = $(printf '%.4g' "$srf_k") v∥) |
| run length per rate | strain $ss_strain, the first $ss_tr left out | travel v∥ t = $srf_travel r0 (equivalent strain $(awk -v k="$srf_k" -v t="$srf_travel" 'BEGIN { printf "%.3g", k * t }')), the first $srf_tr r0 left out |
| integrator | $(param "$ssf" integrator), Δt = $(param "$ssf" dt) | $(param "$srff" integrator), Δt = $(param "$srff" dt) |
| wall time (2 processes on 2 cores) | $(wall ss) | $(wall srf-cpv) |

The shear-reversal scan (\`docs/examples/reproduce-reversal.ini\`): SS,
N = $rev_n, φ = $(param "$revf" phi), γ̇ = $(echo "${rev_rates//,/, }"), strain
$(param "$revf" strain) with γ̇ → −γ̇ every $(param "$revf" reverse_every), one fresh packing
(seed $(param "$revf" seed)) per rate; wall time $(wall reversal). The
fine runs for G2(t) (below) with their \`softdisk corr\`: $(wall fine).

## Exponents beside the paper's

Errors are 1σ: the covariance error of the fit and, for β, the bootstrap
over points (200 resamples); χ²/dof says how well the model describes the
points with their block-averaging errors.

| quantity | SS here | SS paper | SRF-CPV here | SRF paper |
|---|---|---|---|---|
| HB exponent β | $(hbcell ss hb_beta) | ≈ 2.3 | $(hbcell srf-cpv hb_beta) | ≈ 1.7 |
| yield stress σ_c [ε/r0²] / yield force f_c [ε/r0] | $(hbcell ss hb_sigma_c) | – | $(hbcell srf-cpv hb_f_c) | f_c^∞ = 0.071 p0 r0 |
| HB fit χ²/dof | $(printf '%.3g' "$(key "$OUT/ss/fit.txt" hb_chi2_per_dof)") | | $(printf '%.3g' "$(key "$OUT/srf-cpv/fit.txt" hb_chi2_per_dof)") | |
| rms δv ~ rate^b | $(pm "$(key "$OUT/ss/fit.txt" dv_b)" "$(err "$OUT/ss/fit.txt" dv_b)") | 0.67 | $(pm "$(key "$OUT/srf-cpv/fit.txt" dv_b)" "$(err "$OUT/srf-cpv/fit.txt" dv_b)") | 0.75 |
| ξ ~ rate^−a: −a | $(powcell ss xi) | −0.26 | $(powcell srf-cpv xi) | −0.11 |
| ξ ~ (s − s_c)^−ν: −ν (s_c of the HB fit) | $(powcell ss xi_stress) | −0.6 | $(powcell srf-cpv xi_stress) | −0.19 |
| t* (1/e) ~ rate^−η: −η | $(powcell ss tstar_1e) | −0.93 | $(powcell srf-cpv tstar_1e) | −0.93 |
| t* (exponential fit) ~ rate^−η: −η | $(powcell ss tstar_fit) | −0.93 | $(powcell srf-cpv tstar_fit) | −0.93 |
| t* (shear reversal, N = $rev_n) ~ γ̇^−η: −η | $(powcell reversal tstar) | −0.93 | – | – |

The rate is γ̇ for SS and γ̇^R = 2√N v∥/L for SRF. Scales of the SS
packing: $scales. SRF packing: p0 = $p0_srf ε/r0², so the fitted
f_c = $(awk -v f="$fc" -v p="$p0_srf" 'BEGIN { if (f == "nan") print "–"; else printf "%.3g", f / p }') p0 r0 (paper, N → ∞: 0.071).
$([ "$srf_over" -eq 0 ] && echo "Every SRF run stayed below p/p0 = 1.05 at every sample (no phase separation by SPEC §10's criterion)." || echo "**$srf_over SRF run(s) reached p/p0 ≥ 1.05 (phase separation by SPEC §10's criterion); see the table.**")

### β over windows of rates

The same fit (tools/powfit.c --hb, the fit and bootstrap of
\`softdisk flowcurve\`) on parts of the curve: a β that moves by more
than its error when the fastest or slowest rates are left out is still
drifting towards its asymptotic value.

$(hbtable)

## Per rate

Means after the transient with Flyvbjerg–Petersen block-averaging errors
(docs/run.md); ξ and t* with the errors of \`softdisk corr\`, which treat
snapshots and time origins as independent and so understate the scatter.

### SS

$(rowtable ss)

### SRF-CPV

$(rowtable srf-cpv)

### Shear reversal (SS, N = $rev_n, γ̇ → −γ̇ every strain $(param "$revf" reverse_every), strain $(param "$revf" strain))

t* = t_f − t_i, the time from a reversal until σ first reaches −σ̄
(docs/reversal.md), mean over the reversals that reach it, error sd/√R.

| γ̇ [1/t0] | t* [t0] | reversals reaching −σ̄ | t*·γ̇ |
|---|---|---|---|
$(awk '{ printf "| %.4g | %.4g ± %.2g | %d | %.3g |\n", $1, $2, $3, $4, $1 * $2 }' "$OUT/reversal/tstar.tsv")

## Plots

SS flow curve and its Herschel–Bulkley fit:

![SS flow curve](rheology/ss-flowcurve.png)
![SS HB fit](rheology/ss-hb.png)

SRF-CPV flow curve and its Herschel–Bulkley fit:

![SRF flow curve](rheology/srf-cpv-flowcurve.png)
![SRF HB fit](rheology/srf-cpv-hb.png)

G2(r) at every rate (flow-curve runs, r_max = 15) and G2(t) (fine runs, time scaled by the rate):

![SS correlations](rheology/ss-corr.png)
![SRF correlations](rheology/srf-cpv-corr.png)

ξ and t* against the rate:

![lengths and times](rheology/lengths-times.png)

EOF
cat "${FINDINGS:-tools/reproduce_small.md}" | sed \
    -e "s/@SS_N@/$ss_n/g" -e "s/@SRF_N@/$srf_n/g" \
    -e "s/@TS_SS_LO@/$ts_ss_lo/g" -e "s/@TS_SRF_LO@/$ts_srf_lo/g" \
    -e "s/@SS_AVG@/$(awk -v a="$ss_strain" -v b="$ss_tr" 'BEGIN { print a - b }')/g" \
    -e "s/@SRF_AVG@/$(awk -v k="$srf_k" -v a="$srf_travel" -v b="$srf_tr" 'BEGIN { printf "%.2g", k * (a - b) }')/g"
} > "$tmp"
mv "$tmp" "$DOC"
say "wrote $DOC and the plots in $DOCDIR"
