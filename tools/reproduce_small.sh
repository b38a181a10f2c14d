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
#    the Herschel-Bulkley fit; the largest p/p0 of every SRF run (physics.md §10:
#    no phase separation while p/p0 < 1.05).
# 4. The plots into DOCDIR (default docs/rheology/) and DOC, written under a
#    temporary name and renamed. Errors everywhere in the convention of
#    docs/fit.md: (cov), (cov*sqrt(chi2/dof)), and the bootstrap or n/a.
# 5. The closing findings (section 5b): prose whose every number is read
#    from the run folders and tables, and whose every claim beyond a
#    number is worded by a test on them; a claim whose source is missing
#    stops the script (die) rather than being printed unchecked.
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
# One `softdisk run` of REV_INI per rate of its "# scan rates =" line
# (rates=... in REV_ARGS replaces it; the other REV_ARGS override keys;
# JOBS at a time) into OUT/reversal/rate-R; a folder with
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
rev_rates=$(sed -n 's/^# scan rates = *//p' "$REV_INI")
[ -n "$rev_rates" ] || die "$REV_INI has no '# scan rates = r1,r2,...' line"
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
# Every fitted number carries the errors of docs/fit.md: (cov), the
# covariance error with the point errors taken as known, and
# (cov*sqrt(chi2/dof)), the same scaled to the scatter; HB fits also the
# bootstrap or n/a.
# key FILE NAME: the number after "NAME " in a name-value file (fit.txt,
# corr.txt, summary.txt), or "nan" (no such line, or "NAME none (why)").
key() { awk -v k="$2" '$1 == k && $2 ~ /^[-+]?[0-9.]+([eE][-+]?[0-9]+)?$/ { print $2; f = 1; exit }
                       END { if (!f) print "nan" }' "$1"; }
# err FILE NAME: the first error "+- E" on NAME's line (the cov error, or
# the only one), or "nan".
err() { awk -v k="$2" '$1 == k && $3 == "+-" { print $4; f = 1; exit } END { if (!f) print "nan" }' "$1"; }
# errs FILE NAME: the scaled error "+- S (cov*sqrt(chi2/dof))", or "nan".
errs() { awk -v k="$2" '$1 == k && $6 == "+-" && $8 == "(cov*sqrt(chi2/dof))" { print $7; f = 1; exit }
                        END { if (!f) print "nan" }' "$1"; }
# boot FILE NAME: the bootstrap error "+- B (bootstrap)" ("n/a" if none).
boot() { awk -v k="$2" '$1 == k && $11 == "(bootstrap)" { print $10; f = 1; exit }
                        END { if (!f) print "nan" }' "$1"; }
# range FILE NAME END: the end (1 first, 2 last) of the fit range
# "x = a..b UNIT" on NAME's line of a corr.txt, or "nan".
range() { awk -v k="$2" -v e="$3" '$1 == k && match($0, / [rt] = [^ ]+\.\.[^ ]+ /) {
              split(substr($0, RSTART + 5, RLENGTH - 6), v, /\.\./); print v[e]; f = 1; exit }
              END { if (!f) print "nan" }' "$1"; }
# lastlag FILE: "t C" of the last row of a corr_t.csv.
lastlag() { awk -F, '$1 ~ /^[0-9]/ { t = $1; c = $2 } END { print (t == "" ? "nan nan" : t " " c) }' "$1"; }
# spacing FILE: the first lag t > 0 of a corr_t.csv (the snapshot spacing).
spacing() { awk -F, '$1 ~ /^[0-9]/ && $1 > 0 { print $1; f = 1; exit } END { if (!f) print "nan" }' "$1"; }

# table NAME: OUT/NAME/rates.tsv, one line per rate:
#  1 rate  2 s  3 s_err  4 x  5 rms  6 rms_err  7 xi  8 xi_err
#  9 ts1e  10 ts1e_err  11 tsfit  12 tsfit_err  13 pmax
#  14 ts1e_flow  15 ts1e_flow_err  16 dt_fine  17 dt_flow
#  18 xi_err_scaled  19 tsfit_err_scaled  20 L  21 xi_r_last  22 rmax
#  23 t_last  24 C_last (fine run: the last kept lag)
#  25 ts1e_a  26 ts1e_flow_a (the lag before each crossing, t0)
# (x: gdot for SS, gdot_R for SRF; xi from the flow-curve run, t* from the
# fine run, ts1e_flow from the flow-curve run's snapshots; dt_*: snapshot
# spacings in t0; pmax: largest p/p0 over the flow-curve run, SRF; errors:
# the cov ones unless _scaled)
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
        rmax=$(sed -n '1s/.*--rmax \([^ ]*\) .*/\1/p' "$c")
        echo "$rate $s $se $x $rms $rmse $(key "$c" xi) $(err "$c" xi)" \
             "$(key "$cf" tstar_1e) $(err "$cf" tstar_1e)" \
             "$(key "$cf" tstar_fit) $(err "$cf" tstar_fit) $pmax" \
             "$(key "$c" tstar_1e) $(err "$c" tstar_1e)" \
             "$(spacing "${cf%corr.txt}corr_t.csv") $(spacing "$dir/corr_t.csv")" \
             "$(errs "$c" xi) $(errs "$cf" tstar_fit) $(key "$c" L)" \
             "$(range "$c" xi 2) ${rmax:-nan} $(lastlag "${cf%corr.txt}corr_t.csv")" \
             "$(awk '$1 == "tstar_1e" && $2 != "none" { sub(/.*between t = /, ""); print $1; f = 1 } END { if (!f) print "nan" }' "$cf")" \
             "$(awk '$1 == "tstar_1e" && $2 != "none" { sub(/.*between t = /, ""); print $1; f = 1 } END { if (!f) print "nan" }' "$c")"
    done > "$OUT/$name/rates.tsv"
}
table ss
table srf-cpv

# pow NAME XCOL YCOL ECOL LABEL [SC]: power law of column YCOL against
# column XCOL (minus SC when given) of rates.tsv, weighted by the cov
# errors of column ECOL, written to OUT/NAME/pow-LABEL.txt as powfit's
# line (a '#' line naming the columns, then "b b_err b_err_scaled A A_err
# A_err_scaled chi2 dof p doubts n") or "failed WHY".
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
# The error convention of docs/fit.md in markdown: "V ± E (cov) ± S
# (cov·√(χ²/dof))", and "± B (bootstrap)" or "bootstrap n/a" for HB fits.
COV='(cov)'; SCALED='(cov·√(χ²/dof))'
pm() { # V E S: "V ± E (cov) ± S (cov·√(χ²/dof))", %.3g
    printf '%.3g ± %.2g %s ± %.2g %s' "$1" "$2" "$COV" "$3" "$SCALED"
}
powline() { grep -v '^#' "$OUT/$1/pow-$2.txt"; }
powcell() { # [-] NAME LABEL: the exponent (sign flipped with -) of pow-LABEL.txt
    local neg=1 b be bs c2 dof p doubts
    if [ "$1" = - ]; then neg=-1; shift; fi
    if [ "$(powline "$1" "$2" | cut -d' ' -f1)" = failed ]; then
        echo "no fit: $(powline "$1" "$2" | cut -d' ' -f2-)"; return; fi
    read -r b be bs _ _ _ c2 dof p doubts _ <<< "$(powline "$1" "$2")"
    printf '%s (χ²/dof = %.3g/%s, p = %.2g%s)' \
        "$(pm "$(awk -v b="$b" -v s="$neg" 'BEGIN { print s * b }')" "$be" "$bs")" \
        "$c2" "$dof" "$p" "$(case $doubts in *chi2*) echo ': **χ²/dof ≫ 1**';; esac)"
}
hbcell() { # NAME KEY: "V ± cov ± scaled ± boot" from fit.txt
    local f=$OUT/$1/fit.txt v
    v=$(key "$f" "$2")
    if [ "$v" = nan ]; then echo "no fit"; return; fi
    printf '%s ± %s' "$(pm "$v" "$(err "$f" "$2")" "$(errs "$f" "$2")")" \
        "$(b=$(boot "$f" "$2"); [ "$b" = n/a ] && echo "n/a (bootstrap)" || printf '%.2g (bootstrap)' "$b")"
}
hbwarn() { # NAME: the hb_warning lines of fit.txt as one sentence, or ""
    sed -n 's/^hb_warning \(.*\)/\1/p' "$OUT/$1/fit.txt" | awk 'NR > 1 { printf "; " } { printf "%s", $0 }'
}
hbtable() { # the window fits of both scenes
    local name n f lo hi
    echo "| scene | rates used | β ± $COV ± $SCALED ± (bootstrap) | σ_c or f_c ± $COV ± $SCALED | χ²/dof, p |"
    echo "|---|---|---|---|---|"
    for name in ss srf-cpv; do
        n=$(wc -l < "$OUT/$name/rates.tsv")
        for f in "$OUT/$name"/hb-*.txt; do
            lo=${f##*/hb-}; hi=${lo#*-}; hi=${hi%.txt}; lo=${lo%%-*}
            if [ "$(cut -d' ' -f1 "$f")" = failed ]; then
                echo "| $name | $lo–$hi of $n | no fit: $(cut -d' ' -f2- "$f") | | |"
                continue
            fi
            grep -v '^#' "$f" |
            awk -v name="$name" -v lo="$lo" -v hi="$hi" -v n="$n" -v r="$OUT/$name/rates.tsv" '
                BEGIN { while ((getline l < r) > 0) { k++; split(l, a, " "); x[k] = a[4] } }
                { bb = ($4 == "n/a") ? "n/a" : sprintf("%.2g", $4)
                  printf "| %s | %d–%d of %d (%.3g … %.3g) | %.3g ± %.2g ± %.2g ± %s | %.4g ± %.2g ± %.2g | %.3g/%d, p = %.2g%s |\n",
                  name, lo, hi, n, x[lo], x[hi], $1, $2, $3, bb, $5, $6, $7, $9, $10, $11,
                  ($12 == "-") ? "" : " (doubts: " $12 ")" }'
        done | sort -t'|' -k3,3
    done
}
wall() { [ -s "$OUT/$1.wall" ] && awk '{ printf "%.1f min", $1 / 60 }' "$OUT/$1.wall" || echo "unknown"; }
rowtable() { # NAME: the per-rate table
    local name=$1
    if [ "$name" = ss ]; then
        echo "| γ̇ [1/t0] | σ [ε/r0²] | rms δv [r0/t0] | ξ [r0] ± $COV ± $SCALED | t* 1/e [t0] | t* fit [t0] ± $COV ± $SCALED | t*·γ̇ | snapshots every [t0] | flow run: t* 1/e [t0], snapshots every [t0] |"
        echo "|---|---|---|---|---|---|---|---|---|"
        awk '{ printf "| %.4g | %.5g ± %.2g | %.4g ± %.2g | %.3g ± %.2g ± %.2g | %.4g ± %.2g | %.4g ± %.2g ± %.2g | %.3g | %.4g | %.4g ± %.2g, %.4g |\n",
                 $1, $2, $3, $5, $6, $7, $8, $18, $9, $10, $11, $12, $19, $9 * $4, $16, $14, $15, $17 }' "$OUT/$name/rates.tsv"
    else
        echo "| v∥ [r0/t0] | γ̇^R [1/t0] | f [ε/r0] | rms δv [r0/t0] | ξ [r0] ± $COV ± $SCALED | t* 1/e [t0] | t* fit [t0] ± $COV ± $SCALED | t*·γ̇^R | snapshots every [t0] | flow run: t* 1/e [t0], snapshots every [t0] | max p/p0 |"
        echo "|---|---|---|---|---|---|---|---|---|---|---|"
        awk '{ printf "| %.4g | %.4g | %.5g ± %.2g | %.4g ± %.2g | %.3g ± %.2g ± %.2g | %.4g ± %.2g | %.4g ± %.2g ± %.2g | %.3g | %.4g | %.4g ± %.2g, %.4g | %s |\n",
                 $1, $4, $2, $3, $5, $6, $7, $8, $18, $9, $10, $11, $12, $19, $9 * $4, $16, $14, $15, $17, $13 }' "$OUT/$name/rates.tsv"
    fi | sed -e 's/nan ± nan ± nan/–/g' -e 's/nan ± nan/–/g'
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

# --- 5b. the findings ----------------------------------------------------------
# The closing prose: every number in it is read from the run folders and
# the tables above, and every sentence that says more than a number is
# chosen by the numbers (each "if" below), so a rerun with other
# parameter files cannot leave a claim standing that its tables deny.
# Numbers typed in are the paper's (PAPER_*: critical-yielding-rheology.tex,
# physics.md §10) or the code's constants (R_MAX_DEFAULT: softdisk corr's r_max).
PAPER_SS_N=65536        # the largest SS size of the paper
PAPER_SRF_N=16384       # the SRF size of the paper
PAPER_BETA_SS=2.3; PAPER_BETA_SRF=1.7
PAPER_FC=0.071          # f_c^inf / (p0 r0), phi = 0.925
PAPER_ETA=0.93          # t* ~ rate^-0.93
PAPER_XI_SS=0.26; PAPER_XI_SRF=0.11
PAPER_DV_SS=0.67; PAPER_DV_SRF=0.75
R_MAX_DEFAULT=15        # softdisk corr: r_max = min(15 r0, L/2)
# calc EXPR [VAR=VALUE ...]: an awk expression, printed with %.2g unless
# it formats itself.
calc() {
    local e=$1 a; shift
    for a in "$@"; do case $a in *=nan|*=n/a|*=) echo nan; return ;; esac; done
    awk "$@" "BEGIN { v = $e; if (v == v + 0) printf \"%.2g\", v; else print v }"
}
pexp() { local b; b=$(powb "$1" "$2"); [ "$b" = nan ] && echo "(no fit)" || printf '%.2g' "$b" | sed 's/^-/−/'; }
powb() { local l; l=$(powline "$1" "$2"); [ "$(echo "$l" | cut -d' ' -f1)" = failed ] && echo nan || echo "$l" | cut -d' ' -f1; }
powf() { local l; l=$(powline "$1" "$2"); [ "$(echo "$l" | cut -d' ' -f1)" = failed ] && echo nan || echo "$l" | cut -d' ' -f"$3"; }
findings() {
    local ssr=$OUT/ss/rates.tsv srfr=$OUT/srf-cpv/rates.tsv
    local b_ss b_srf bb_ss bb_srf sc_ss p0perf rel perf_row plat0 plat_all
    echo "## What finite size and short runs do to these numbers"
    echo
    echo "Generated with the tables above from the same folders: every number"
    echo "below is read from them, and the wording follows the numbers."
    echo
    # One packing per scene; the block errors.
    plat_all=0; plat0=0
    for d in "$OUT"/ss/rate-* "$OUT"/srf-cpv/rate-*; do
        plat_all=$((plat_all + 1))
        awk '$1 == "sigma[eps/r0^2]" || $1 == "f[eps/r0]" { exit $7 == 0 ? 0 : 1 }' "$d/summary.txt" &&
            plat0=$((plat0 + 1))
    done
    printf '**One packing per scene.** The paper averages over many independent\n'
    printf 'configurations; here each scene has one FIRE packing and one run per\n'
    printf 'rate. The errors are Flyvbjerg–Petersen block errors inside one run;\n'
    if [ "$plat0" -gt 0 ]; then
        printf 'in %s of the %s flow-curve runs the average of σ or f reached no\n' "$plat0" "$plat_all"
        printf 'blocking plateau (plateau 0 in `summary.txt`), so those errors are the\n'
        printf 'errors at the last level with 16 blocks, lower bounds.'
    else
        printf 'every flow-curve average reached its blocking plateau.'
    fi
    printf ' The Herschel–Bulkley χ²/dof is %s (SS) and %s (SRF-CPV),\n' \
        "$(printf '%.3g' "$(key "$OUT/ss/fit.txt" hb_chi2_per_dof)")" \
        "$(printf '%.3g' "$(key "$OUT/srf-cpv/fit.txt" hb_chi2_per_dof)")"
    printf 'with p = %s and %s; the scatter between packings, which the paper'"'"'s\n' \
        "$(printf '%.2g' "$(key "$OUT/ss/fit.txt" hb_chi2_p)")" "$(printf '%.2g' "$(key "$OUT/srf-cpv/fit.txt" hb_chi2_p)")"
    printf 'averages include, is not in these errors.\n\n'

    # SS: beta and its windows.
    b_ss=$(key "$OUT/ss/fit.txt" hb_beta); bb_ss=$(boot "$OUT/ss/fit.txt" hb_beta)
    sc_ss=$(key "$OUT/ss/fit.txt" hb_sigma_c)
    read -r wmin wmax emin emax <<< "$(cat "$OUT"/ss/hb-*.txt | { grep -v -e '^#' -e '^failed' || true; } |
        awk 'NR == 1 { a = b = $1; c = d = $2 } { if ($1 < a) a = $1; if ($1 > b) b = $1; if ($2 < c) c = $2; if ($2 > d) d = $2 }
             END { if (NR) printf "%.3g %.3g %.2g %.2g\n", a, b, c, d; else print "nan nan nan nan" }')"
    if [ "$ss_n" -ge "$PAPER_SS_N" ]; then
        printf '**SS at N = %s is at least the paper'"'"'s largest size (%s)**, so finite size\n' "$ss_n" "$PAPER_SS_N"
        printf 'enters the SS numbers no more than it enters the paper'"'"'s. '
    else
        printf '**SS at N = %s is 1/%s of the paper'"'"'s largest size (%s).** ' "$ss_n" \
            "$(awk -v n="$ss_n" -v p="$PAPER_SS_N" 'BEGIN { printf "%.3g", p / n }')" "$PAPER_SS_N"
    fi
    printf 'The window fits give β from %s to %s\n' "$wmin" "$wmax"
    printf 'whichever end of the curve is left out, with cov errors %s–%s; the full\n' "$emin" "$emax"
    printf 'curve gives β = %s, %s the paper'"'"'s %s' "$(printf '%.3g' "$b_ss")" \
        "$(calc 'b - p' -v b="$b_ss" -v p="$PAPER_BETA_SS" | awk '{ print ($1 < 0 ? -$1 " below" : $1 " above") }')" "$PAPER_BETA_SS"
    if [ "$bb_ss" != n/a ] && [ "$bb_ss" != nan ]; then
        printf ' (%s bootstrap errors).' "$(calc '(b - p) / e' -v b="$b_ss" -v p="$PAPER_BETA_SS" -v e="$bb_ss" | tr -d -)"
    else
        printf ' (no bootstrap error: %s).' "$(sed -n 's/^hb_bootstrap_ok .*(\(.*\))/\1/p' "$OUT/ss/fit.txt")"
    fi
    perf_row=$(awk -F'|' -v dt="$(param "$ssf" dt)" -v ig="$(param "$ssf" integrator)" \
        '{ for (i = 1; i <= NF; i++) gsub(/^ +| +$/, "", $i) } $2 == "ss" && $3 == ig && $4 + 0 == dt + 0 { split($12, r, " "); print $11, r[1]; exit }' docs/performance.md)
    if [ -n "$perf_row" ]; then
        read -r p0perf rel <<< "$perf_row"
        rel=${rel#+}
        printf ' The time step is not the cause: %s at Δt = %s moved σ̄ by %s of\n' "$(param "$ssf" integrator)" "$(param "$ssf" dt)" "$rel"
        printf 'itself (σ̄ = %s at γ̇ = 1e-4, docs/performance.md), %s %% of σ − σ_c at\n' "$p0perf" \
            "$(awk -v r="$rel" -v m="$p0perf" -v sc="$sc_ss" 'NR == 1 { printf "%.2g", 100 * r * m / ($2 - sc) }' "$ssr")"
        printf 'the slowest rate.'
    else
        die "docs/performance.md has no row 'ss | $(param "$ssf" integrator) | $(param "$ssf" dt)': the time-step claim of the findings has no source"
    fi
    printf ' Each rate averages a strain of %s, and the slowest rate'"'"'s G2(t)\n' "$(awk -v a="$ss_strain" -v b="$ss_tr" 'BEGIN { print a - b }')"
    printf 'lifetime is γ̇ t* = %s, so each window holds about %s lifetimes.\n\n' "$ts_ss_lo" \
        "$(awk -v a="$ss_strain" -v b="$ss_tr" -v t="$ts_ss_lo" 'BEGIN { printf "%.2g", (a - b) / t }')"

    # SRF: size, averages, beta, f_c.
    b_srf=$(key "$OUT/srf-cpv/fit.txt" hb_beta); bb_srf=$(boot "$OUT/srf-cpv/fit.txt" hb_beta)
    printf '**SRF-CPV at N = %s is %s the paper'"'"'s %s**, and each rate\n' "$srf_n" \
        "$(awk -v n="$srf_n" -v p="$PAPER_SRF_N" 'BEGIN { if (n >= p) printf "%.3g times", n / p; else printf "1/%.3g of", p / n }')" "$PAPER_SRF_N"
    printf 'averages an equivalent strain of %s (travel %s r0). β = %s' \
        "$(awk -v k="$srf_k" -v a="$srf_travel" -v b="$srf_tr" 'BEGIN { printf "%.2g", k * (a - b) }')" \
        "$(awk -v a="$srf_travel" -v b="$srf_tr" 'BEGIN { print a - b }')" "$(printf '%.3g' "$b_srf")"
    printf ' (the paper: %s; SS here %s)' "$PAPER_BETA_SRF" "$(printf '%.3g' "$b_ss")"
    if [ "$bb_srf" != n/a ] && [ "$bb_srf" != nan ] && [ "$bb_ss" != n/a ] && [ "$bb_ss" != nan ]; then
        printf '; its bootstrap error is %s times that of SS, and the SS–SRF\n' "$(calc 'a / b' -v a="$bb_srf" -v b="$bb_ss")"
        printf 'difference is %s combined bootstrap errors' "$(calc '(s - r) / sqrt(a * a + b * b)' -v s="$b_ss" -v r="$b_srf" -v a="$bb_srf" -v b="$bb_ss" | tr -d -)"
    fi
    printf '. The fitted f_c/(p0 r0) = %s is %s times the paper'"'"'s %s;\n' \
        "$(awk -v f="$fc" -v p="$p0_srf" 'BEGIN { if (f == "nan") print "–"; else printf "%.3g", f / p }')" \
        "$(awk -v f="$fc" -v p="$p0_srf" -v q="$PAPER_FC" 'BEGIN { if (f == "nan") print "–"; else printf "%.2g", f / p / q }')" "$PAPER_FC"
    printf 'physics.md §9 explains why the paper'"'"'s f scale cannot be matched (compare\n'
    printf 'the CSF sweep of `softdisk fc-sweep`, docs/sweep.md). '
    awk 'NR <= 2 { f[NR] = $2; e[NR] = $3 } END { d = (f[2] - f[1]) / sqrt(e[1] * e[1] + e[2] * e[2]); if (d < 0) d = -d
         printf "The two slowest rates give f = %.4g ± %.2g and %.4g ± %.2g ε/r0, %.2g combined errors apart%s\n",
                f[1], e[1], f[2], e[2], d, d < 2 ? ": the curve flattens onto f_c there, which pins f_c and makes β sensitive to the slowest points." : "." }' "$srfr"
    if [ "$srf_over" -eq 0 ]; then
        printf 'No SRF run reached p/p0 = 1.05 (largest: %s), so none of these points\n' "$(awk 'NR == 1 || $13 > m { m = $13 } END { print m }' "$srfr")"
        printf 'is in the phase-separated branch the paper excludes.\n\n'
    else
        printf '**%s SRF run(s) reached p/p0 ≥ 1.05: phase separation by physics.md §10'"'"'s\n' "$srf_over"
        printf 'criterion; those points are in the branch the paper excludes.**\n\n'
    fi

    # xi: the window of softdisk corr and the box.
    printf '**ξ and the measuring window.** `softdisk corr` sums G2(r) to r_max =\n'
    printf 'min(%s r0, L/2) (here %s r0 for SS, %s r0 for SRF). At the slowest SS rate\n' "$R_MAX_DEFAULT" \
        "$(awk 'NR == 1 { print $22 }' "$ssr")" "$(awk 'NR == 1 { print $22 }' "$srfr")"
    printf 'ξ = %s r0, at the two slowest SRF rates %s and %s r0.' \
        "$(awk 'NR == 1 { printf "%.2g", $7 }' "$ssr")" "$(awk 'NR == 1 { printf "%.2g", $7 }' "$srfr")" "$(awk 'NR == 2 { printf "%.2g", $7 }' "$srfr")"
    for name in ss srf-cpv; do
        awk -v name="$name" -v dr=0.5 '$21 != "nan" && $21 + dr >= $22 { k++; r = r (r ? ", " : "") sprintf("%.3g", $4) }
             END { if (k) printf " In %s the fit range of %d rate(s) (rate %s) runs to the last bin: G2 is still above the fit floor at r_max, and those ξ are the decay length of the first r_max of the decay.", (name == "ss" ? "SS" : "SRF"), k, r }' "$OUT/$name/rates.tsv"
    done
    printf ' With that caveat, SS gives ξ ~ γ̇^%s (the paper: −%s) and SRF\n' "$(pexp ss xi)" "$PAPER_XI_SS"
    printf 'ξ^R ~ (γ̇^R)^%s (the paper: −%s), ' "$(pexp srf-cpv xi)" "$PAPER_XI_SRF"
    awk -v a="$(powb ss xi)" -v b="$(powb srf-cpv xi)" 'BEGIN { if (a == "nan" || b == "nan") print "one of the fits failed;";
         else if (-a > -b) print "ξ growing faster towards slow rates in SS, the ordering of the paper;"; else print "ξ growing faster in SRF, the reverse of the paper'"'"'s ordering;" }'
    printf 'against s − s_c the exponents (%s and %s) inherit the uncertainty of s_c.\n' \
        "$(pexp ss xi_stress)" "$(pexp srf-cpv xi_stress)"
    printf 'The SRF box is L = %s r0 wide, %s times the largest SRF ξ (%s r0),\n' \
        "$(awk 'NR == 1 { printf "%.4g", $20 }' "$srfr")" \
        "$(awk 'NR == 1 || $7 > m { m = $7; L = $20 } END { printf "%.2g", L / m }' "$srfr")" \
        "$(awk 'NR == 1 || $7 > m { m = $7 } END { printf "%.3g", m }' "$srfr")"
    printf 'and the SS box L = %s r0, %s times its largest ξ. ' \
        "$(awk 'NR == 1 { printf "%.4g", $20 }' "$ssr")" "$(awk 'NR == 1 || $7 > m { m = $7; L = $20 } END { printf "%.2g", L / m }' "$ssr")"
    for name in ss srf-cpv; do
        printf '%s: the G2(r) fit warns of χ²/dof ≫ 1 at %s of %s rates. ' "$([ $name = ss ] && echo SS || echo SRF)" \
            "$(grep -l '^warning xi: chi2' "$OUT/$name"/rate-*/corr.txt 2>/dev/null | wc -l)" "$(wc -l < "$OUT/$name/rates.tsv")"
    done
    printf '\n\n'

    # t*: snapshot spacing against t*.
    printf '**t* needs snapshots closer than t*.** The flow-curve runs took snapshots\n'
    printf 'every %s strain (SS) and %s r0 of travel (SRF); ' "$(param "$ssf" snapshot_spacing)" "$(param "$srff" snapshot_spacing)"
    for name in ss srf-cpv; do
        awk -v name="$name" '$26 == 0 { k++ } END { printf "in %s their G2(t) is below 1/e at the first lag at %d of %d rates%s", (name == "ss" ? "SS" : "SRF"), k, NR, (name == "ss" ? "; " : " ") }' "$OUT/$name/rates.tsv"
    done
    printf '(there the crossing interpolates between lag 0 and one lag). The t* of the\n'
    printf 'tables and of the exponents come from the fine runs, whose spacing'
    for name in ss srf-cpv; do
        awk -v name="$name" '$9 != "nan" && $16 != "nan" { r = $9 / $16; if (!k || r < m) { m = r; at = $1 }; k++; if (r < 8) { b++; l = l (l ? ", " : "") sprintf("%.3g (t*/%.2g)", $1, r) } }
             END { printf " in %s is ", (name == "ss" ? "SS" : "SRF");
                   if (!b) printf "below t*/8 at every rate (at most t*/%.2g)", m;
                   else printf "below t*/8 except at rate %s", l
                   printf "%s", (name == "ss" ? ";" : ".") }' "$OUT/$name/rates.tsv"
    done
    awk '$26 != "nan" && $26 > 0 && $9 != "nan" { d = ($14 - $9) / $9; if (d < 0) d = -d; if (d > m) m = d; k++ }
         NR == 1 { lo = ($14 - $9) / $9; r0 = $1 }
         END { printf " In SS the flow and fine runs agree within %.2g %% at the %d rates where the flow run resolves t*, and at the slowest rate (γ̇ = %.3g) the flow run'"'"'s t* is %.2g %% %s.", 100 * m, k, r0, 100 * (lo < 0 ? -lo : lo), (lo > 0 ? "longer" : "shorter") }' "$ssr"
    printf ' SS gives t* ~ γ̇^%s (the paper: −%s); γ̇ t* runs from %s to %s\n' "$(pexp ss tstar_1e)" "$PAPER_ETA" \
        "$(awk 'NR == 1 { printf "%.2g", $9 * $4 }' "$ssr")" "$(awk '{ v = $9 * $4 } END { printf "%.2g", v }' "$ssr")"
    printf 'from the slowest to the fastest rate. The exponential fits differ from the\n'
    printf 'crossings by at most %s %% in SS and %s %% in SRF.\n\n' \
        "$(awk '$9 != "nan" && $11 != "nan" { d = ($11 - $9) / $9; if (d < 0) d = -d; if (d > m) m = d } END { printf "%.3g", 100 * m }' "$ssr")" \
        "$(awk '$9 != "nan" && $11 != "nan" { d = ($11 - $9) / $9; if (d < 0) d = -d; if (d > m) m = d } END { printf "%.3g", 100 * m }' "$srfr")"

    # SRF G2(t): the tail.
    printf '**The tail of G2(t) in SRF.** At the last kept lag of the fine runs\n'
    awk '{ if (NR == 1 || $24 < lo) lo = $24; if (NR == 1 || $24 > hi) hi = $24; if (NR == 1 || $23 < tl) tl = $23; if ($23 > th) th = $23 }
         END { printf "(t = %.4g … %.4g t0) SRF G2(t) is still %.2g … %.2g", tl, th, lo, hi;
               if (lo > 0.1) printf ": it does not decay to zero in the window, and with a tail near 1/e the crossing lands on the fast drop or on the slow tail depending on noise."; else printf "." }' "$srfr"
    awk '$9 != "nan" { if (k && $9 > prev) up = 1; prev = $9; k++ }
         END { if (up) printf " The SRF t* are not monotonic in the rate, so neither SRF t* exponent means much; a lasting part of the direction of δv = v − v∥ n̂ (the directions n̂ are quenched) would do this, and t* of G2(t) minus its plateau, over longer windows, is not measured.\n\n";
               else printf " The SRF t* fall monotonically with the rate.\n\n" }' "$srfr"

    # Shear reversal.
    printf '**Shear reversal measures a different time.** t_f − t_i is the time for\n'
    printf 'σ to travel from +σ̄ to −σ̄, so γ̇ t* (%s) is the strain the reversed flow\n' \
        "$(awk 'NR == 1 || $1 * $2 < lo { lo = $1 * $2 } $1 * $2 > hi { hi = $1 * $2 } END { printf "%.2g–%.2g", lo, hi }' "$OUT/reversal/tstar.tsv")"
    printf 'needs to rebuild the opposite stress, against G2(t) lifetimes γ̇ t* of %s in SS.\n' \
        "$(awk 'NR == 1 || $9 * $4 < lo { lo = $9 * $4 } $9 * $4 > hi { hi = $9 * $4 } END { printf "%.2g–%.2g", lo, hi }' "$ssr")"
    printf 'It gives t* ~ γ̇^%s ± %.2g (cov) ± %.2g %s with χ²/dof = %.3g/%s, against γ̇^%s for\n' \
        "$(pexp reversal tstar)" "$(powf reversal tstar 2)" "$(powf reversal tstar 3)" "$SCALED" \
        "$(powf reversal tstar 7)" "$(powf reversal tstar 8)" "$(pexp ss tstar_1e)"
    printf 'the G2(t) crossing (the paper: −%s). At the fastest rate the reversed leg needs\n' "$PAPER_ETA"
    printf '%s of the %s unit(s) of strain it has, and carries memory of the previous\n' \
        "$(awk '{ v = $1 * $2 } END { printf "%.2g", v }' "$OUT/reversal/tstar.tsv")" "$(param "$revf" reverse_every)"
    printf 'legs (docs/reversal.md).\n\n'

    # rms dv.
    printf '**rms δv** against the rate: b = %s (SS, the paper: %s) and %s (SRF, the\n' \
        "$(printf '%.3g' "$(key "$OUT/ss/fit.txt" dv_b)")" "$PAPER_DV_SS" "$(printf '%.3g' "$(key "$OUT/srf-cpv/fit.txt" dv_b)")"
    printf 'paper: %s), with χ²/dof = %s and %s for errors of at most %s %% and %s %%.' "$PAPER_DV_SRF" \
        "$(calc 'c / d' -v c="$(key "$OUT/ss/fit.txt" dv_chi2)" -v d="$(key "$OUT/ss/fit.txt" dv_dof)")" \
        "$(calc 'c / d' -v c="$(key "$OUT/srf-cpv/fit.txt" dv_chi2)" -v d="$(key "$OUT/srf-cpv/fit.txt" dv_dof)")" \
        "$(awk '$6 / $5 > m { m = $6 / $5 } END { printf "%.2g", 100 * m }' "$ssr")" \
        "$(awk '$6 / $5 > m { m = $6 / $5 } END { printf "%.2g", 100 * m }' "$srfr")"
    printf ' The slope between neighbouring rates goes from %s at the slow end to %s at\n' \
        "$(awk 'NR == 1 { x = $4; y = $5 } NR == 2 { printf "%.2g", log($5 / y) / log($4 / x) }' "$ssr")" \
        "$(awk '{ px = x; py = y; x = $4; y = $5 } END { printf "%.2g", log(y / py) / log(x / px) }' "$ssr")"
    printf 'the fast end in SS, and from %s to %s in SRF, so one exponent depends on\n' \
        "$(awk 'NR == 1 { x = $4; y = $5 } NR == 2 { printf "%.2g", log($5 / y) / log($4 / x) }' "$srfr")" \
        "$(awk '{ px = x; py = y; x = $4; y = $5 } END { printf "%.2g", log(y / py) / log(x / px) }' "$srfr")"
    printf 'the window of rates.\n'
}

tmp=$DOC.tmp
{
cat <<EOF
# Rheology at the sizes of one small machine (\`make reproduce-small\`)

Generated by \`make reproduce-small\` (tools/reproduce_small.sh) from the
parameter files \`docs/examples/reproduce-ss.ini\` and
\`docs/examples/reproduce-srf-cpv.ini\` (and \`reproduce-reversal.ini\`);
every number in the tables and in the closing findings is read from the
run folders under \`$OUT\` by that script, nothing is typed in but the
paper's numbers. The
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

Errors are 1σ in the convention of docs/fit.md: $COV is the covariance
error with the errors of the points taken as known, $SCALED the same
scaled to the scatter of the points, and for the Herschel–Bulkley fits
the bootstrap over points (200 resamples; n/a when the resamples cannot
differ from the data, docs/fit.md). χ²/dof and its p-value say how well
the model describes the points with their block-averaging errors; a fit
with p < 0.01 is marked **χ²/dof ≫ 1**, and then only the scaled error
means anything.$([ -n "$(hbwarn ss)" ] && printf '\n**SS Herschel–Bulkley fit: %s.**' "$(hbwarn ss)")$([ -n "$(hbwarn srf-cpv)" ] && printf '\n**SRF-CPV Herschel–Bulkley fit: %s.**' "$(hbwarn srf-cpv)")

| quantity | SS here | SS paper | SRF-CPV here | SRF paper |
|---|---|---|---|---|
| HB exponent β | $(hbcell ss hb_beta) | ≈ 2.3 | $(hbcell srf-cpv hb_beta) | ≈ 1.7 |
| yield stress σ_c [ε/r0²] / yield force f_c [ε/r0] | $(hbcell ss hb_sigma_c) | – | $(hbcell srf-cpv hb_f_c) | f_c^∞ = 0.071 p0 r0 |
| HB fit χ²/dof, p | $(printf '%.3g, p = %.2g' "$(key "$OUT/ss/fit.txt" hb_chi2_per_dof)" "$(key "$OUT/ss/fit.txt" hb_chi2_p)") | | $(printf '%.3g, p = %.2g' "$(key "$OUT/srf-cpv/fit.txt" hb_chi2_per_dof)" "$(key "$OUT/srf-cpv/fit.txt" hb_chi2_p)") | |
| HB bootstrap | $(sed -n 's/^hb_bootstrap_ok //p' "$OUT/ss/fit.txt") | | $(sed -n 's/^hb_bootstrap_ok //p' "$OUT/srf-cpv/fit.txt") | |
| rms δv ~ rate^b | $(pm "$(key "$OUT/ss/fit.txt" dv_b)" "$(err "$OUT/ss/fit.txt" dv_b)" "$(errs "$OUT/ss/fit.txt" dv_b)") | 0.67 | $(pm "$(key "$OUT/srf-cpv/fit.txt" dv_b)" "$(err "$OUT/srf-cpv/fit.txt" dv_b)" "$(errs "$OUT/srf-cpv/fit.txt" dv_b)") | 0.75 |
| ξ ~ rate^−a: −a | $(powcell ss xi) | −0.26 | $(powcell srf-cpv xi) | −0.11 |
| ξ ~ (s − s_c)^−ν: −ν (s_c of the HB fit) | $(powcell ss xi_stress) | −0.6 | $(powcell srf-cpv xi_stress) | −0.19 |
| t* (1/e) ~ rate^−η: −η | $(powcell ss tstar_1e) | −0.93 | $(powcell srf-cpv tstar_1e) | −0.93 |
| t* (exponential fit) ~ rate^−η: −η | $(powcell ss tstar_fit) | −0.93 | $(powcell srf-cpv tstar_fit) | −0.93 |
| t* (shear reversal, N = $rev_n) ~ γ̇^−η: −η | $(powcell reversal tstar) | −0.93 | – | – |

The power laws weight each point by its cov error (the ξ and t* columns
of the per-rate tables).

The rate is γ̇ for SS and γ̇^R = 2√N v∥/L for SRF. Scales of the SS
packing: $scales. SRF packing: p0 = $p0_srf ε/r0², so the fitted
f_c = $(awk -v f="$fc" -v p="$p0_srf" 'BEGIN { if (f == "nan") print "–"; else printf "%.3g", f / p }') p0 r0 (paper, N → ∞: 0.071).
$([ "$srf_over" -eq 0 ] && echo "Every SRF run stayed below p/p0 = 1.05 at every sample (no phase separation by physics.md §10's criterion)." || echo "**$srf_over SRF run(s) reached p/p0 ≥ 1.05 (phase separation by physics.md §10's criterion); see the table.**")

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
findings
} > "$tmp"
mv "$tmp" "$DOC"
say "wrote $DOC and the plots in $DOCDIR"
