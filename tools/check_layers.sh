#!/bin/sh
# make check: the includes of the library point down its layers. A module
# src/LAYER/M.c and its header include/softdisk/M.h may include the
# headers of modules of the same layer or of a layer below it, in the
# order core, io, dynamics, analysis, workflow; src/app may include any.
# Every header must belong to a module.
set -u
cd "$(dirname "$0")/.."
order="core io dynamics analysis workflow app"
rank() { r=0; for l in $order; do [ "$l" = "$1" ] && { echo $r; return; }; r=$((r + 1)); done; echo 99; }
layer_of() { for l in $order; do [ -f "src/$l/$1.c" ] && { echo "$l"; return; }; done; echo none; }
bad=0; n=0
for h in include/softdisk/*.h; do
    m=$(basename "$h" .h)
    [ "$(layer_of "$m")" = none ] && { echo "check-layers: $h has no src/LAYER/$m.c"; bad=1; }
done
for l in $order; do
    for c in src/$l/*.c; do
        [ -f "$c" ] || continue
        m=$(basename "$c" .c)
        mine=$(rank "$l")
        for f in "$c" "include/softdisk/$m.h"; do
            [ -f "$f" ] || continue
            for dep in $(sed -n 's/^#include "softdisk\/\([a-z_0-9]*\)\.h".*/\1/p' "$f"); do
                n=$((n + 1))
                dl=$(layer_of "$dep")
                if [ "$(rank "$dl")" -gt "$mine" ]; then
                    echo "check-layers: $f ($l) includes softdisk/$dep.h ($dl), a layer above it"
                    bad=1
                fi
            done
        done
    done
done
[ "$bad" = 0 ] && echo "check-layers: $n includes, each to its own layer or one below ($order)"
exit "$bad"
