#!/bin/sh
# Install the missing Debian packages of a set (POSIX sh: runs on a bare Debian 12, no make).
#   sh scripts/deps.sh build   deps/build.txt: what building and running need (make, make run)
#   sh scripts/deps.sh test    deps/build.txt and deps/test.txt (make test)
#   sh scripts/deps.sh list build|test   print the set, one package a line (nothing installed)
# Missing packages are installed with apt-get (update first): as root directly, otherwise
# through sudo when it is installed (it may ask for your password); without either it prints
# the exact command to run as root and exits 1.
set -eu
here=$(cd "$(dirname "$0")/.." && pwd)

usage() { echo "usage: sh scripts/deps.sh [list] build|test" >&2; exit 2; }
list_only=0
if [ "${1:-}" = list ]; then list_only=1; shift; fi
case ${1:-build} in
  build) files="$here/deps/build.txt" ;;
  test) files="$here/deps/build.txt $here/deps/test.txt" ;;
  *) usage ;;
esac

# the set: '#' starts a comment, blanks are ignored
# shellcheck disable=SC2086
pkgs=$(sed -e 's/#.*//' -e 's/[[:space:]]//g' -e '/^$/d' $files)
if [ $list_only = 1 ]; then printf '%s\n' "$pkgs"; exit 0; fi

missing=""
for pkg in $pkgs; do
  if ! dpkg-query -W -f='${Status}\n' "$pkg" 2>/dev/null | grep -q "install ok installed"; then
    missing="$missing $pkg"
  fi
done
[ -n "$missing" ] || exit 0
missing=${missing# }
echo "deps: missing Debian packages: $missing" >&2

install="apt-get install -y -q --no-install-recommends $missing"
if [ "$(id -u)" -eq 0 ]; then
  sudo=""
elif command -v sudo >/dev/null 2>&1; then
  sudo="sudo"
  echo "deps: installing them with sudo" >&2
else
  echo "deps: run as root:  apt-get update && $install" >&2
  exit 1
fi
# shellcheck disable=SC2086
if ! $sudo env DEBIAN_FRONTEND=noninteractive apt-get update -q ||
   ! $sudo env DEBIAN_FRONTEND=noninteractive $install; then
  echo "deps: installing failed; as root:  apt-get update && $install" >&2
  exit 1
fi
