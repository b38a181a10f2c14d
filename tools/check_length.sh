#!/bin/sh
# make check: no function in src/ is longer than 120 lines, counted from
# its opening brace to its closing brace (the tree's style puts both at
# the start of a line; docs/architecture.md). Prints the longest.
set -u
cd "$(dirname "$0")/.."
max=${1:-120}
awk -v max="$max" '
    FNR == 1 { name = "" }
    /^[A-Za-z_].*\(/ && !/;[ \t]*$/ { sig = $0; sub(/\(.*/, "", sig); n = split(sig, w, /[ *]+/); name = w[n] }
    /^\{/ { start = FNR; fn = name }
    /^\}/ && start {
        len = FNR - start + 1
        if (len > longest) { longest = len; lname = FILENAME ":" fn }
        if (len > max) { printf "check-length: %s:%d: %s is %d lines (at most %d)\n", FILENAME, start, fn, len, max; bad = 1 }
        start = 0
    }
    END {
        if (!bad) printf "check-length: every function in src/ has at most %d lines (the longest, %s, %d)\n", max, lname, longest
        exit bad
    }' src/*/*.c
