#!/usr/bin/env bash
# Regenerate the golden images of tests/render/golden/ (one per figure of the synthetic result
# built in tests/unit/test_render.c).  Run by `make golden` when a change to the figures is
# intended; commit the new PNGs together with the change and look at them first.
set -eu
here=$(cd "$(dirname "$0")" && pwd)
root=$(cd "$here/../.." && pwd)
BUILD=${BUILD:-build}
bin="$root/$BUILD/tests/test_render"
[ -x "$bin" ] || { echo "regen-golden: $bin missing (make $BUILD/tests/test_render)" >&2; exit 1; }
mkdir -p "$here/golden"
"$bin" --regen-golden "$here/golden"
