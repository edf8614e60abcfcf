#!/usr/bin/env bash
# Render suite: `flexascent plot` end to end on a flown example (every figure at two sizes,
# PNG size and decode checks), bad requests, and the golden images through the unit binary.
set -u
here=$(cd "$(dirname "$0")" && pwd)
source "$here/../lib.sh"
cli="$FA_BIN/flexascent"
tmp=$(mktemp -d); trap 'rm -rf "$tmp"' EXIT

png_size() { python3 - "$1" <<'PY'
import struct, sys
d = open(sys.argv[1], 'rb').read(33)
assert d[:8] == b'\x89PNG\r\n\x1a\n', 'not a PNG'
w, h = struct.unpack('>II', d[16:24])
print(f"{w}x{h}")
PY
}

if [ ! -x "$cli" ]; then fail "cli binary" "$cli missing"; summary; exit; fi
"$cli" example >"$tmp/spec.json" 2>"$tmp/err" && ok "example spec" || fail "example spec" "$(cat "$tmp/err")"
"$cli" run "$tmp/spec.json" -o "$tmp/result.json" 2>"$tmp/err"
rc=$?; [ $rc -eq 0 ] && ok "example flies" || fail "example flies" "rc $rc $(head -c 300 "$tmp/err")"

for fig in wind trajectory attitude modes slosh bending bending-envelope deformed; do
  for size in 1200x800 400x300; do
    w=${size%x*}; h=${size#*x}
    out="$tmp/$fig-$size.png"
    if "$cli" plot "$tmp/result.json" --figure "$fig" -o "$out" --width "$w" --height "$h" 2>"$tmp/err"; then
      got=$(png_size "$out" 2>&1)
      [ "$got" = "$size" ] && ok "plot $fig $size" || fail "plot $fig $size" "PNG is $got"
    else
      fail "plot $fig $size" "$(head -c 300 "$tmp/err")"
    fi
  done
done

"$cli" plot "$tmp/result.json" --figure bending --t0 60 --t1 80 --normalize -o "$tmp/b.png" 2>"$tmp/err" \
  && ok "plot bending window normalized" || fail "plot bending window normalized" "$(cat "$tmp/err")"
"$cli" plot "$tmp/result.json" --figure deformed --time 40 -o "$tmp/d.png" 2>"$tmp/err" \
  && ok "plot deformed at 40 s" || fail "plot deformed at 40 s" "$(cat "$tmp/err")"

# the example assessed, with a crosswind (the wind 30 deg off the flight azimuth): the margins
# and q-alpha figures, the bending and deformed figures in both planes
python3 - "$tmp/spec.json" "$tmp/assessed.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
w = s['wind']
s['wind'] = {'altitude': w['altitude'], 'speed': [abs(v) for v in w['headwind']],
             'direction': [30.0 if v >= 0 else 210.0 for v in w['headwind']], 'flight_azimuth': 0}
s['allowables'] = {'line_load': [{'from': 0, 'to': 180, 'compression': 60000, 'tension': 40000}],
                   'q_alpha': 5000}
json.dump(s, open(sys.argv[2], 'w'))
PY
"$cli" run "$tmp/assessed.json" -o "$tmp/assessed-result.json" 2>"$tmp/err"
rc=$?; [ $rc -eq 0 ] && ok "assessed example with a crosswind flies (GO)" || fail "assessed example flies" "rc $rc $(head -c 300 "$tmp/err")"
for fig in margins q-alpha bending bending-envelope deformed; do
  out="$tmp/assessed-$fig.png"
  if "$cli" plot "$tmp/assessed-result.json" --figure "$fig" -o "$out" --width 900 --height 600 2>"$tmp/err"; then
    got=$(png_size "$out" 2>&1)
    [ "$got" = "900x600" ] && ok "plot $fig (two planes, assessed)" || fail "plot $fig (two planes, assessed)" "PNG is $got"
  else
    fail "plot $fig (two planes, assessed)" "$(head -c 300 "$tmp/err")"
  fi
done
"$cli" plot "$tmp/result.json" --figure q-alpha -o "$tmp/qa.png" 2>"$tmp/err" \
  && ok "plot q-alpha without allowables" || fail "plot q-alpha without allowables" "$(cat "$tmp/err")"

bad() { # NAME EXPECTED_WORD ARGS...
  local name=$1 word=$2; shift 2
  "$cli" plot "$tmp/result.json" "$@" 2>"$tmp/err" >/dev/null
  local rc=$?
  if [ $rc -eq 2 ] && grep -q "$word" "$tmp/err"; then ok "$name"; else fail "$name" "rc $rc: $(head -c 200 "$tmp/err")"; fi
}
bad "unknown figure" figure --figure nope -o "$tmp/x.png"
bad "width 0" width --figure wind --width 0 -o "$tmp/x.png"
bad "width 100000" width --figure wind --width 100000 -o "$tmp/x.png"
bad "time outside" time --figure deformed --time 9999 -o "$tmp/x.png"
bad "t1 before t0" t1 --figure bending --t0 50 --t1 20 -o "$tmp/x.png"
bad "missing -o" "missing -o" --figure wind
bad "non-numeric width" "not a number" --figure wind --width abc -o "$tmp/x.png"
bad "margins without allowables" "allowables" --figure margins -o "$tmp/x.png"

"$cli" example rigid >"$tmp/rigid.json" 2>/dev/null && "$cli" run "$tmp/rigid.json" -o "$tmp/rigid-result.json" 2>/dev/null
if [ -s "$tmp/rigid-result.json" ]; then
  "$cli" plot "$tmp/rigid-result.json" --figure modes -o "$tmp/x.png" 2>"$tmp/err"
  rc=$?; [ $rc -eq 2 ] && grep -q "modes" "$tmp/err" && ok "modes on a rigid result" || fail "modes on a rigid result" "rc $rc $(cat "$tmp/err")"
fi
[ ! -e "$tmp/x.png" ] && ok "no file on bad requests" || fail "no file on bad requests" "x.png written"

# golden images: compared with a tolerance inside the unit binary
if [ -x "$FA_BIN/tests/test_render" ]; then
  (cd "$FA_ROOT" && "$FA_BIN/tests/test_render") >"$tmp/unit.log" 2>&1 \
    && ok "test_render (goldens, pixels, threads)" || fail "test_render" "$(grep -E 'FAILED|ERROR|differ' "$tmp/unit.log" | head -5)"
fi
summary
