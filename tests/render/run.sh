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

# a sounding with a 3 km gap, flown and plotted: the real PNG has the gap's band (orange, 65 %
# toward white: RENDER_WIND_GAP_COLOR, render.h) over the gap's rows and nowhere else but the
# legend swatch; and the same result without the gap has no band colour at all
python3 - "$tmp/spec.json" "$tmp/gap.json" <<'PY'
import json, sys
s = json.load(open(sys.argv[1]))
rows = ['altitude_m,speed_mps,direction_deg'] + [f'{h},{10 + h / 1000},270' for h in range(0, 3001, 250)] \
     + [f'{h},{13 + h / 2000},270' for h in range(6000, 40001, 250)]
s['wind'] = {'csv': '\n'.join(rows) + '\n', 'flight_azimuth': 90}
json.dump(s, open(sys.argv[2], 'w'))
PY
band_rows() { python3 - "$1" <<'PY'
import struct, sys, zlib, json
d = open(sys.argv[1], 'rb').read()
pos, idat, w = 8, b'', 0
while pos < len(d):
    n, t = struct.unpack('>I4s', d[pos:pos + 8]); c = d[pos + 8:pos + 8 + n]; pos += 12 + n
    if t == b'IHDR': w, h, bd, ct = struct.unpack('>IIBB', c[:10]); bpp = {2: 3, 6: 4}[ct]
    elif t == b'IDAT': idat += c
raw = zlib.decompress(idat); stride = w * bpp; prev = bytearray(stride); rows = []; i = 0
for y in range(h):
    f = raw[i]; line = bytearray(raw[i + 1:i + 1 + stride]); i += 1 + stride
    for x in range(stride):
        a = line[x - bpp] if x >= bpp else 0; b = prev[x]; cc = prev[x - bpp] if x >= bpp else 0
        if f == 1: line[x] = (line[x] + a) & 255
        elif f == 2: line[x] = (line[x] + b) & 255
        elif f == 3: line[x] = (line[x] + (a + b) // 2) & 255
        elif f == 4:
            p = a + b - cc; pa, pb, pc = abs(p - a), abs(p - b), abs(p - cc)
            line[x] = (line[x] + (a if pa <= pb and pa <= pc else b if pb <= pc else cc)) & 255
    rows.append(line); prev = line
band = (255, 210, 171)
def isband(px): return all(abs(px[k] - band[k]) <= 6 for k in range(3))
wide = [y for y in range(h) if sum(isband(rows[y][x * bpp:x * bpp + 3]) for x in range(w)) > w // 2]
small = [y for y in range(h) if 0 < sum(isband(rows[y][x * bpp:x * bpp + 3]) for x in range(w)) <= w // 2]
print(json.dumps({'wide': len(wide), 'wide_span': (wide[-1] - wide[0] + 1) if wide else 0, 'small': len(small)}))
PY
}
"$cli" run "$tmp/gap.json" -o "$tmp/gap-result.json" 2>"$tmp/err" && ok "a sounding with a 3 km gap flies" || fail "gap sounding flies" "$(head -c 300 "$tmp/err")"
check_jq "the result's wind_qc has the gap" "$tmp/gap-result.json" '.wind_qc.gaps | length == 1 and (.[0].bottom - 3000 / 0.3048 | fabs) < 1e-6 and (.[0].top - 6000 / 0.3048 | fabs) < 1e-6'
"$cli" plot "$tmp/gap-result.json" --figure wind -o "$tmp/gap.png" 2>"$tmp/err"
band_rows "$tmp/gap.png" >"$tmp/gap-band.json"
# the altitude axis spans about 0..80 kft in ~640 plot rows: the 3 km (9843 ft) band is ~80 rows, all
# of them wide (across the panel, >= 15 asked), the swatch a few short rows in the legend
check_jq "wind figure: the gap is a band across the panel, the legend swatch the only other" "$tmp/gap-band.json" \
  '.wide >= 15 and .wide == .wide_span and .small >= 3 and .small <= 20'
jq '.wind_qc.gaps = []' "$tmp/gap-result.json" >"$tmp/nogap-result.json"
"$cli" plot "$tmp/nogap-result.json" --figure wind -o "$tmp/nogap.png" 2>"$tmp/err"
band_rows "$tmp/nogap.png" >"$tmp/nogap-band.json"
check_jq "wind figure: no gap, no band colour" "$tmp/nogap-band.json" '.wide == 0 and .small == 0'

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
