#!/usr/bin/env python3
"""make check-tutorial: every command of docs/tutorial/*.md gives the
output the text shows.

In a chapter, a fenced block opened with ```console holds commands, each
on a line starting with "$ ", each followed by the lines it prints on
standard output. The chapter's commands run in order, in one fresh
temporary folder (so a file one command writes, the next can read), with
`softdisk` the build's binary; each command's standard output must be
exactly the lines that follow it (blank lines after them aside; an
output line may not start with "$ "). Usage:
  tools/check_tutorial.py BUILD/softdisk [CHAPTER.md ...]
"""
import os
import shutil
import subprocess
import sys
import tempfile


def blocks(path):
    """(line number, command, expected lines) of every console block."""
    out, cur, inside = [], None, False
    with open(path, encoding="utf-8") as fp:
        for n, line in enumerate(fp, 1):
            line = line.rstrip("\n")
            if not inside:
                inside = line.strip() == "```console"
                continue
            if line.strip() == "```":
                inside = False
                if cur:
                    out.append(cur)
                cur = None
                continue
            if line.startswith("$ "):
                if cur:
                    out.append(cur)
                cur = (n, line[2:], [])
            elif cur is None:
                sys.exit(f"{path}:{n}: output before any command in a console block")
            else:
                cur[2].append(line)
    if inside:
        sys.exit(f"{path}: a console block is not closed")
    return out


def main():
    binary = os.path.abspath(sys.argv[1])
    chapters = sys.argv[2:] or sorted(
        os.path.join("docs/tutorial", f)
        for f in os.listdir("docs/tutorial") if f.endswith(".md"))
    bindir = tempfile.mkdtemp(prefix="tutorial-bin-")
    os.symlink(binary, os.path.join(bindir, "softdisk"))
    env = dict(os.environ, PATH=bindir + os.pathsep + os.environ["PATH"],
               OMP_NUM_THREADS="1", LC_ALL="C")
    failed = total = 0
    for ch in chapters:
        work = tempfile.mkdtemp(prefix="tutorial-")
        cmds = blocks(ch)
        for n, cmd, want in cmds:
            total += 1
            r = subprocess.run(cmd, shell=True, cwd=work, env=env,
                               capture_output=True, text=True)
            got = r.stdout.rstrip("\n").split("\n") if r.stdout else []
            while want and want[-1] == "":
                want = want[:-1]  # blank lines between commands
            if got != want or r.returncode != 0:
                failed += 1
                print(f"check-tutorial: {ch}:{n}: $ {cmd}")
                print(f"  exit status {r.returncode}; stderr: {r.stderr.strip()[:300]}")
                for k in range(max(len(got), len(want))):
                    g = got[k] if k < len(got) else "(nothing)"
                    w = want[k] if k < len(want) else "(nothing)"
                    if g != w:
                        print(f"  line {k + 1}: the text says {w!r}, it printed {g!r}")
        shutil.rmtree(work)
        print(f"check-tutorial: {ch}: {len(cmds)} commands")
    shutil.rmtree(bindir)
    if failed:
        print(f"check-tutorial: {failed} of {total} commands print other than the text")
        return 1
    print(f"check-tutorial: all {total} commands of {len(chapters)} chapters print what the text shows")
    return 0


if __name__ == "__main__":
    sys.exit(main())
