#!/bin/sh
# Run every test program and the extra checks; print cmocka's output, then
# one line "N passed, N failed". Usage:
#   run.sh TESTBIN... -- "name:command"...
# A test program that crashes counts every test it did not finish as failed.
set -u
passed=0
failed=0
log=$(mktemp)
trap 'rm -f "$log"' EXIT
while [ $# -gt 0 ] && [ "$1" != "--" ]; do
    bin=$1
    shift
    "$bin" >"$log" 2>&1
    status=$?
    cat "$log"
    total=$(sed -n 's/.*Running \([0-9][0-9]*\) test(s).*/\1/p' "$log" | head -n 1)
    ok=$(grep -c '^\[       OK \]' "$log")
    [ -n "$total" ] || total=1
    if [ "$status" -ne 0 ] && [ "$ok" -ge "$total" ]; then
        echo "run.sh: $bin exited with status $status" >&2
        ok=$((total - 1))
    fi
    passed=$((passed + ok))
    failed=$((failed + total - ok))
done
[ $# -gt 0 ] && shift
for check in "$@"; do
    name=${check%%:*}
    cmd=${check#*:}
    if sh -c "$cmd"; then
        passed=$((passed + 1))
    else
        echo "[  FAILED  ] $name"
        failed=$((failed + 1))
    fi
done
echo "$passed passed, $failed failed"
[ "$failed" -eq 0 ]
