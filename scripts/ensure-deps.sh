#!/bin/sh
# Make sure the Debian packages softdisk builds against are installed.
# As root, install the missing ones with apt-get; otherwise print the exact
# command and fail. Usage: scripts/ensure-deps.sh PACKAGE...
set -u
missing=""
for p in "$@"; do
    if command -v dpkg-query >/dev/null 2>&1; then
        st=$(dpkg-query -W -f='${Status}' "$p" 2>/dev/null || true)
        case "$st" in
        *"install ok installed"*) continue ;;
        esac
    fi
    missing="$missing $p"
done
[ -z "$missing" ] && exit 0
if ! command -v apt-get >/dev/null 2>&1; then
    echo "softdisk: missing packages:$missing (no apt-get here: install them with your package manager)" >&2
    exit 1
fi
if [ "$(id -u)" -ne 0 ]; then
    echo "softdisk: missing Debian packages. Install them with:" >&2
    echo "    sudo apt-get install$missing" >&2
    exit 1
fi
echo "softdisk: installing missing Debian packages:$missing" >&2
export DEBIAN_FRONTEND=noninteractive
# shellcheck disable=SC2086
if ! apt-get install -y -q $missing >&2; then
    apt-get update -q >&2 && apt-get install -y -q $missing >&2 || {
        echo "softdisk: apt-get could not install:$missing" >&2
        exit 1
    }
fi
