#!/usr/bin/env bash
# Which codec compresses the stored documents (docs/server.md, "Disk"): ratio and speed of
# zlib, zstd and lz4 on the example's result document and on its spec.
#   bench/codecs.sh        (needs zlib1g-dev, libzstd-dev, liblz4-dev; BUILD=build)
set -eu
root=$(cd "$(dirname "$0")/.." && pwd)
B="$root/${BUILD:-build}"
t=$(mktemp -d); trap 'rm -rf "$t"' EXIT
cc -O2 -o "$t/compare" "$root/bench/codecs/compare.c" -lz -lzstd -llz4
"$B/flexascent" example > "$t/spec.json"
"$B/flexascent" run "$t/spec.json" -o "$t/result.json" 2>/dev/null
echo "== the example's result document"; "$t/compare" "$t/result.json"
echo "== the example's spec"; "$t/compare" "$t/spec.json"
