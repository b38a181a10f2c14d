#!/bin/sh
# Run every cmocka test of every test program alone (SD_TEST_FILTER), so a
# test that relies on another having run before it fails here. Prints one
# line per failure and a count; exit status 1 if any test failed alone.
#   alone.sh BUILD TEST...      (make check-alone)
set -u
build=$1
shift
log=$(mktemp)
trap 'rm -f "$log"' EXIT
n=0
bad=0
for t in "$@"; do
    # The names in the test table, also where a call spans two lines.
    for name in $(tr '\n' ' ' <"tests/test_$t.c" |
        grep -o 'cmocka_unit_test[a-z_]*( *[A-Za-z0-9_]*' | sed 's/.*( *//'); do
        n=$((n + 1))
        SOFTDISK_BIN=$build/softdisk BUILD=$build SD_TEST_FILTER=$name \
            "$build/test/test_$t" >"$log" 2>&1
        status=$?
        ok=$(grep -c '^\[       OK \]' "$log")
        if [ "$status" -ne 0 ] || [ "$ok" -ne 1 ]; then
            echo "check-alone: $name of test_$t fails when run alone:"
            tail -n 5 "$log"
            bad=$((bad + 1))
        fi
    done
done
if [ "$n" -eq 0 ]; then
    echo "check-alone: no test found"
    exit 1
fi
echo "check-alone: $((n - bad)) of $n tests pass when run alone"
[ "$bad" -eq 0 ]
