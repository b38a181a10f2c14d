#!/bin/sh
# Crash safety: a run killed with SIGKILL at K random moments (resumed after
# each) gives series.csv, final.xyz and summary.txt byte-identical to the
# uninterrupted run; after every kill, every file under its final name is
# whole (the state files parse, the checkpoint passes its checksum). A kill
# counts only if it landed mid-run (the process died of SIGKILL before
# summary.txt was written); fewer than K such kills is a failure. Then
# SIGINT: a checkpoint, exit status 3 and a resume hint; and a damaged
# checkpoint is refused and the previous one used.
#   kill_resume.sh BIN [KILLS]     (make check: 3 kills; make check-kill: 20)
set -u
bin=$1
kills=${2:-3}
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
checkpoint_every = 150
INI
t0=$(date +%s%N)
"$bin" run "$dir/s.ini" out="$dir/full" --quiet >/dev/null || exit 1
t1=$(date +%s%N)
full_rows=$(wc -l <"$dir/full/series.csv")
# The delays between kills are random, with a mean of a third of the
# uninterrupted run's wall time divided by K and at most 1.8 times that,
# so all K kills fall in its first 60 % even on a faster machine (each
# resume also repeats up to checkpoint_every steps).
full_ms=$(( (t1 - t0) / 1000000 ))
mean_ms=$(( full_ms / (3 * kills) ))
[ "$mean_ms" -ge 10 ] || mean_ms=10

# Every file under a final name must be whole: xyz files read back with
# eval, the checkpoint with a resume of a copy (which refuses a bad one).
check_whole() {
    for f in initial.xyz final.xyz; do
        if [ -f "$1/$f" ] && ! "$bin" eval "$1/$f" >/dev/null 2>&1; then
            echo "kill-resume: $1/$f is not a whole state file"
            exit 1
        fi
    done
    if [ -f "$1/checkpoint.bin" ]; then
        rm -rf "$dir/probe"
        cp -r "$1" "$dir/probe"
        rm -f "$dir/probe/checkpoint.prev.bin"
        if ! "$bin" run --resume "$dir/probe" --quiet >/dev/null 2>"$dir/probe.err"; then
            echo "kill-resume: the checkpoint left by a kill is refused:"
            cat "$dir/probe.err"
            exit 1
        fi
    fi
}

"$bin" run "$dir/s.ini" out="$dir/killed" --quiet >/dev/null 2>&1 &
pid=$!
k=0
late=0
seed=$$
while [ "$k" -lt "$kills" ]; do
    # A pseudo-random delay of 0.2..1.8 mean_ms (an LCG on the shell's pid).
    seed=$(( (seed * 1103515245 + 12345) % 2147483648 ))
    ms=$(( mean_ms / 5 + seed % (mean_ms * 8 / 5 + 1) ))
    sleep "$(printf '%d.%03d' $((ms / 1000)) $((ms % 1000)))"
    kill -KILL "$pid" 2>/dev/null
    wait "$pid" 2>/dev/null
    status=$?
    if [ "$status" -eq 0 ]; then
        break # it finished first (a kill of a finished process does nothing)
    fi
    if [ "$status" -ne 137 ]; then
        echo "kill-resume: the run exited with status $status, not by SIGKILL"
        exit 1
    fi
    if [ -f "$dir/killed/summary.txt" ]; then
        late=$((late + 1)) # killed after the results were written
    else
        k=$((k + 1))
    fi
    check_whole "$dir/killed"
    if [ -f "$dir/killed/checkpoint.bin" ] || [ -f "$dir/killed/checkpoint.prev.bin" ]; then
        "$bin" run --resume "$dir/killed" --quiet >/dev/null 2>&1 &
    else
        "$bin" run "$dir/s.ini" out="$dir/killed" --force --quiet >/dev/null 2>&1 &
    fi
    pid=$!
done
wait "$pid" 2>/dev/null
if [ "$k" -lt "$kills" ]; then
    echo "kill-resume: only $k of $kills SIGKILLs landed mid-run ($late after summary.txt): the run finished first"
    exit 1
fi
# Finish if the last process was itself a kill victim's restart.
"$bin" run --resume "$dir/killed" --quiet >/dev/null || exit 1
for f in series.csv final.xyz summary.txt; do
    cmp -s "$dir/full/$f" "$dir/killed/$f" || {
        echo "kill-resume: $f differs after $k kills and resumes"
        exit 1
    }
done
ls "$dir/killed" | grep -q '\.tmp\.' && {
    echo "kill-resume: temporary files left after the final resume"
    exit 1
}
echo "kill-resume: $k SIGKILLs landed mid-run at random moments (mean spacing $mean_ms ms, run of $full_rows rows and $full_ms ms), each resumed: series.csv, final.xyz, summary.txt byte-identical; every visible file whole"

# SIGINT: a checkpoint, exit status 3, a message saying how to resume. The
# signal is sent once a first checkpoint exists, so the one written on
# SIGINT moves it to checkpoint.prev.bin, the fallback tested below.
"$bin" run "$dir/s.ini" out="$dir/int" --quiet >/dev/null 2>"$dir/int.err" &
pid=$!
i=0
while [ ! -f "$dir/int/checkpoint.bin" ] && [ $i -lt 200 ]; do
    sleep 0.05
    i=$((i + 1))
done
kill -INT "$pid" 2>/dev/null
wait "$pid"
status=$?
grep -q "Resume with: softdisk run --resume" "$dir/int.err" || {
    echo "kill-resume: no resume hint after SIGINT (status $status)"
    cat "$dir/int.err"
    exit 1
}
[ "$status" -eq 3 ] || { echo "kill-resume: SIGINT gave exit status $status, not 3"; exit 1; }
# Damage the newest checkpoint: refused, and the previous one is used.
if [ ! -f "$dir/int/checkpoint.prev.bin" ]; then
    echo "kill-resume: no checkpoint.prev.bin after SIGINT: the damaged-checkpoint case cannot be tested"
    exit 1
fi
cp "$dir/int/checkpoint.bin" "$dir/undamaged.bin"
printf 'XXXX' | dd of="$dir/int/checkpoint.bin" bs=1 seek=100 conv=notrunc 2>/dev/null
if cmp -s "$dir/int/checkpoint.bin" "$dir/undamaged.bin" ||
    [ "$(wc -c <"$dir/int/checkpoint.bin")" -ne "$(wc -c <"$dir/undamaged.bin")" ]; then
    echo "kill-resume: writing XXXX at byte 100 did not damage checkpoint.bin in place"
    exit 1
fi
"$bin" run --resume "$dir/int" >/dev/null 2>"$dir/int2.err" || {
    echo "kill-resume: the resume after a damaged checkpoint failed:"
    cat "$dir/int2.err"
    exit 1
}
grep -q "checksum mismatch.*resuming from the previous checkpoint" "$dir/int2.err" || {
    echo "kill-resume: a damaged checkpoint was not refused with a message"
    cat "$dir/int2.err"
    exit 1
}
for f in series.csv final.xyz summary.txt; do
    cmp -s "$dir/full/$f" "$dir/int/$f" || {
        echo "kill-resume: $f differs after SIGINT, a damaged checkpoint and resume"
        exit 1
    }
done
echo "kill-resume: SIGINT gave status 3 and a resume hint; checkpoint.bin damaged (4 bytes at offset 100) was refused (\"checksum mismatch\" on stderr) and checkpoint.prev.bin used; byte-identical"
