#!/bin/sh
# The two commands of the README's quick start, for a machine that has nothing but Debian 12
# (no make, no compiler):
#   ./bootstrap.sh run    install what building and running need (deps/build.txt), then
#                         `make run`: build everything, start flexascentd on 127.0.0.1:8080
#   ./bootstrap.sh test   install that and the test packages (deps/test.txt), then `make test`
# Further arguments go to make (e.g. ./bootstrap.sh test -j2).  Packages come from apt-get:
# as root directly, as another user through sudo; without sudo it prints the command to run
# as root.  POSIX sh, so `sh bootstrap.sh run` works too.
set -eu
cd "$(dirname "$0")"
case ${1:-} in
  run) set="build" ;;
  test) set="test" ;;
  *) echo "usage: ./bootstrap.sh run|test [make arguments]" >&2; exit 2 ;;
esac
goal=$1; shift
sh scripts/deps.sh "$set"
exec make "$goal" "$@"
