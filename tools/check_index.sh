#!/bin/sh
# make check: every test, function and file that docs/README.md (the
# reader's index) names exists, so the index cannot point at nothing.
set -u
cd "$(dirname "$0")/.."
bad=0; n=0
for t in $(grep -o '`test_[a-z_0-9]*`' docs/README.md | tr -d '`' | sort -u); do
    n=$((n + 1))
    grep -rqw "$t" tests/ || { echo "check-index: docs/README.md names $t, no test has it"; bad=1; }
done
for f in $(grep -o 'src/[a-z_/]*\.c\|include/softdisk/[a-z_]*\.h\|docs/[a-z_]*\.md\|tests/test_[a-z_]*\.c' docs/README.md | sort -u); do
    n=$((n + 1))
    [ -f "$f" ] || { echo "check-index: docs/README.md names $f, which does not exist"; bad=1; }
done
for f in $(grep -o '(tutorial/[^)]*)' docs/README.md | tr -d '()' | sort -u); do
    n=$((n + 1))
    [ -f "docs/$f" ] || { echo "check-index: docs/README.md links $f, which does not exist"; bad=1; }
done
for fn in $(grep -o 'sd_[a-z_0-9]*' docs/README.md | sort -u); do
    n=$((n + 1))
    grep -rqw "$fn" src include || { echo "check-index: docs/README.md names $fn, which is defined nowhere"; bad=1; }
done
[ "$bad" = 0 ] && echo "check-index: the $n tests, files and functions docs/README.md names exist"
exit "$bad"
