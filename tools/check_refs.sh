#!/bin/sh
# make check: every "§n" or "§n.m" citation in the repository names a
# heading of docs/physics.md ("## n." or "### n.m"), and nothing refers to
# a document outside the repository (a shared folder beside it).
set -u
cd "$(dirname "$0")/.."
bad=0
heads=$(sed -n 's/^## \([0-9][0-9]*\)\. .*/\1/p; s/^### \([0-9][0-9]*\.[0-9][0-9]*\) .*/\1/p' docs/physics.md)
files=$(git ls-files 2>/dev/null | grep -v -e '^tests/fuzz/corpus/' -e '\.png$' -e '\.bin$')
[ -n "$files" ] || files=$(find src include tests tools docs golden scripts README.md Makefile -type f ! -name '*.png' ! -name '*.bin' 2>/dev/null)
n=0
for ref in $(grep -ohE '§ ?[0-9]+(\.[0-9]+)?' $files | tr -d '§ ' | sort -u); do
    n=$((n + 1))
    if ! printf '%s\n' "$heads" | grep -qx "$ref"; then
        echo "check-refs: §$ref is not a heading of docs/physics.md:"
        grep -nE "§ ?$ref([^0-9.]|\$|\.[^0-9])" $files | head -n 3
        bad=1
    fi
done
if grep -nw 'SPEC' $files | grep -v '^tools/check_refs.sh:'; then
    echo "check-refs: a citation of SPEC, which is not in the repository (cite docs/physics.md)"
    bad=1
fi
if grep -n '\.\./shared' $files; then
    echo "check-refs: the repository refers to a folder outside it"
    bad=1
fi
[ "$bad" = 0 ] && echo "check-refs: $n section numbers cited, each a heading of docs/physics.md; nothing refers outside the repository"
exit "$bad"
