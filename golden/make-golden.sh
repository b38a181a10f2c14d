#!/bin/sh
# Regenerate the regression goldens into a new folder and show how they
# differ from golden/; golden/ itself is never overwritten. A change to
# golden/ is its own commit that says why.
# Usage: golden/make-golden.sh BUILD/softdisk OUTDIR BUILD/golden_ss
set -eu
bin=$1
out=$2
ss=$3
mkdir -p "$out/packing" "$out/integrate"
"$ss" >"$out/integrate/ss_heun_n64_200.txt"
"$ss" srf >"$out/integrate/cpv_heun_n64_200.txt"
for pot in harmonic hertzian; do
    name=n256_phi0.9137_${pot}_seed20261212
    "$bin" init --n 256 --phi 0.9137 --potential "$pot" --seed 20261212 \
        --quiet -o "$out/packing/$name.xyz" >"$out/packing/$name.report"
done
status=0
for f in "$out"/packing/*.xyz "$out"/integrate/*.txt; do
    g=golden/$(basename "$(dirname "$f")")/$(basename "$f")
    if [ ! -f "$g" ]; then
        echo "new: $g"
        status=1
    elif ! cmp -s "$f" "$g"; then
        echo "differs: $g"
        diff "$g" "$f" | head -n 20
        status=1
    fi
done
[ "$status" -eq 0 ] && echo "golden: regression goldens unchanged"
echo "new files in $out"
exit 0
