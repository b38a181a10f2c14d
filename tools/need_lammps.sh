# Sourced by tools/bench_lammps.sh and tools/crossval_lammps.sh: defines
# say and die (messages on stderr prefixed by $SAY_AS), checks that $BIN is
# built, and makes sure Debian's LAMMPS (lmp) is there, installing it as
# root, else printing the apt-get line and exiting 1; sets LMP_VERSION.
say() { printf '%s\n' "$SAY_AS: $*" >&2; }
die() {
    say "$*"
    exit 1
}

[ -x "$BIN" ] || die "$BIN is missing: run make first"
if ! command -v lmp >/dev/null 2>&1; then
    if [ "$(id -u)" -ne 0 ]; then
        say "LAMMPS (lmp) is missing. Install it with:"
        say "    sudo apt-get install -y --no-install-recommends lammps"
        exit 1
    fi
    say "installing Debian's lammps"
    export DEBIAN_FRONTEND=noninteractive
    apt-get install -y -q --no-install-recommends lammps >&2 ||
        { apt-get update -q >&2 &&
            apt-get install -y -q --no-install-recommends lammps >&2; } ||
        die "apt-get could not install lammps"
fi
LMP_VERSION=$(dpkg-query -W -f='${Version}' lammps 2>/dev/null || echo unknown)
