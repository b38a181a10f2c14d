#!/bin/sh
# A run killed with SIGKILL part way and resumed gives series.csv, final.xyz
# and summary.txt byte-identical to the uninterrupted run. Short form for
# make check: one kill at about 0.3 s into a run of about 1 s.
set -u
bin=$1
dir=$(mktemp -d)
trap 'rm -rf "$dir"' EXIT
cat >"$dir/s.ini" <<INI
scene = ss
n = 512
phi = 0.9137
gdot = 3.7e-4
dt = 0.1
strain = 1.2
transient = 0.3
sample_every = 7
checkpoint_every = 300
INI
"$bin" run "$dir/s.ini" out="$dir/full" --quiet >/dev/null || exit 1
"$bin" run "$dir/s.ini" out="$dir/killed" --quiet >/dev/null 2>&1 &
pid=$!
# Kill once the first checkpoint exists (before it there is nothing to
# resume from), a little later so some rows follow it.
i=0
while [ ! -f "$dir/killed/checkpoint.bin" ] && [ $i -lt 200 ]; do
    sleep 0.05
    i=$((i + 1))
done
sleep 0.1
kill -KILL "$pid" 2>/dev/null
wait "$pid" 2>/dev/null
rows=$(wc -l <"$dir/killed/series.csv" 2>/dev/null || echo 0)
"$bin" run --resume "$dir/killed" --quiet >/dev/null || exit 1
for f in series.csv final.xyz summary.txt; do
    cmp -s "$dir/full/$f" "$dir/killed/$f" || {
        echo "kill-resume: $f differs after SIGKILL (at $rows rows) and resume"
        exit 1
    }
done
echo "kill-resume: SIGKILL at $rows of $(wc -l <"$dir/full/series.csv") rows, resumed: series.csv, final.xyz, summary.txt byte-identical"
# SIGINT: a checkpoint, exit status 3, a message saying how to resume.
"$bin" run "$dir/s.ini" out="$dir/int" --quiet >/dev/null 2>"$dir/int.err" &
pid=$!
sleep 0.3
kill -INT "$pid" 2>/dev/null
wait "$pid"
status=$?
grep -q "Resume with: softdisk run --resume" "$dir/int.err" || {
    echo "kill-resume: no resume hint after SIGINT (status $status)"
    cat "$dir/int.err"
    exit 1
}
[ "$status" -eq 3 ] || { echo "kill-resume: SIGINT gave exit status $status, not 3"; exit 1; }
"$bin" run --resume "$dir/int" --quiet >/dev/null || exit 1
for f in series.csv final.xyz summary.txt; do
    cmp -s "$dir/full/$f" "$dir/int/$f" || {
        echo "kill-resume: $f differs after SIGINT and resume"
        exit 1
    }
done
echo "kill-resume: SIGINT gave status 3 and a resume hint; resumed run byte-identical"
