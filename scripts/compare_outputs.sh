#!/usr/bin/env bash
# Bit-identity check for restructurings: runs the same commands with two tapeline binaries and compares every
# file they write, byte for byte (report.json with its two timing fields, cut_ms and index_build_ms, removed).
# Cases: generate-panel (CAD-like and scan-like), features on the bundled panel, generated scans and the
# Stanford bunny (exact, scan and auto paths; JSON and OBJ import), beautify on the test strokes and on real
# strokes of ../shared/data/strokes ($1 subjects and Quick, Draw!, converted here px -> mm as the tests do),
# cut of the bundled loops on the bundled panel and on a generated scan; pen describe / replay of every real HID
# descriptor and recording of ../shared/data/hid.
# Usage: scripts/compare_outputs.sh OLD_TAPELINE NEW_TAPELINE [WORK_DIR]     (exit 1 on any difference)
set -euo pipefail
old=$(readlink -f "${1:?old tapeline binary}"); new=$(readlink -f "${2:?new tapeline binary}")
cd "$(dirname "$0")/.."
work=${3:-$(mktemp -d)}
mkdir -p "$work"
bunny=/usr/share/glmark2/models/bunny.obj
strokes=../shared/data/strokes

# Real strokes as strokes.json (every 6th $1 file, every drawing's first stroke of each Quick, Draw! file).
python3 - "$strokes" "$work/real_strokes.json" <<'PY'
import json, os, sys, re, glob
root, out = sys.argv[1], sys.argv[2]
strokes = []
files = sorted(glob.glob(os.path.join(root, 'dollar1_unistroke_xml/xml_logs/*/*/*.xml')))[::6]
for f in files:
    pts = re.findall(r'<Point X="(-?[0-9.]+)" Y="(-?[0-9.]+)" T="([0-9]+)"', open(f, encoding='utf-8-sig').read())
    if len(pts) < 2: continue
    t0 = int(pts[0][2])
    strokes.append({"points": [[float(x), -float(y), int(t) - t0, 0.5] for x, y, t in pts]})
for f in sorted(glob.glob(os.path.join(root, 'quickdraw_raw_subset/*.ndjson'))):
    for line in open(f).readlines()[:10]:
        d = json.loads(line)['drawing'][0]
        strokes.append({"points": [[float(x), -float(y), float(t), 0.5] for x, y, t in zip(d[0], d[1], d[2])]})
json.dump({"units": "mm", "strokes": strokes}, open(out, 'w'))
print(f"compare: {len(strokes)} real strokes")
PY

run_cases() {  # $1 binary, $2 output dir
  local t=$1 o=$2
  mkdir -p "$o"
  "$t" generate-panel --faces 60000 --out "$o/gen_cad" >/dev/null
  "$t" generate-panel --faces 20000 --seed 3 --out "$o/gen_cad_s3" >/dev/null
  "$t" generate-panel --faces 60000 --triangulation scan --scan-noise 0.05 --out "$o/gen_scan" >/dev/null
  "$t" generate-panel --faces 120000 --triangulation scan --scan-noise 0.1 --seed 5 --out "$o/gen_scan_120k" >/dev/null
  "$t" features --mesh assets/panel/panel.ply --out "$o/features_panel.json" >/dev/null
  "$t" features --mesh "$o/gen_cad_s3/panel.ply" --out "$o/features_cad_s3.json" >/dev/null
  "$t" features --mesh "$o/gen_scan/panel.ply" --out "$o/features_scan.json" >/dev/null
  "$t" features --mesh "$o/gen_scan_120k/panel.ply" --out "$o/features_scan_120k.json" >/dev/null
  "$t" features --mesh "$o/gen_scan/panel.ply" --mode exact --out "$o/features_scan_as_exact.json" >/dev/null
  "$t" features --mesh assets/panel/panel.ply --mode scan --out "$o/features_panel_as_scan.json" >/dev/null
  "$t" features --mesh "$bunny" --out "$o/features_bunny.json" >/dev/null
  "$t" features --mesh "$bunny" --mode exact --out "$o/features_bunny_exact.json" >/dev/null
  "$t" features --mesh assets/panel/panel.ply --import assets/panel/ground_truth.json --out "$o/import.json" >/dev/null
  "$t" beautify --strokes tests/support/strokes_circle_and_dot.json --out "$o/candidates_test.json" >/dev/null 2>&1 || true
  "$t" beautify --strokes "$work/real_strokes.json" --out "$o/candidates_real.json" >/dev/null 2>&1 || true
  "$t" cut --mesh assets/panel/panel.ply --loop assets/loops/glovebox.json --move-out 40 --out "$o/cut_glovebox" >/dev/null
  "$t" cut --mesh assets/panel/panel.ply --loop assets/loops/stack_circle.json --move-out 25 --out "$o/cut_circle" >/dev/null
  "$t" cut --mesh "$o/gen_scan/panel.ply" --loop assets/loops/stack_circle.json --out "$o/cut_scan" >/dev/null
  # A refused cut: the message (stderr) is compared too.
  "$t" cut --mesh "$o/gen_scan/panel.ply" --loop assets/loops/glovebox.json --out "$o/cut_refused" 2>"$o/cut_refused.txt" >/dev/null || true
  # Pen input: every real HID descriptor described, every recording replayed (stdout and stderr compared).
  mkdir -p "$o/pen"
  local d
  for d in ../shared/data/hid/descriptors/*/*.rdesc.bin ../shared/data/hid/recordings/*.hid; do
    "$t" pen describe "$d" >"$o/pen/$(basename "$d").describe.txt" 2>&1 || true
  done
  for d in ../shared/data/hid/recordings/*.hid; do
    "$t" pen replay --json "$d" >"$o/pen/$(basename "$d").replay.txt" 2>&1 || true
  done
  for r in "$o"/cut_*/report.json; do
    [ -f "$r" ] || continue
    python3 -c "import json,sys; d=json.load(open(sys.argv[1])); [d.pop(k,None) for k in ('cut_ms','index_build_ms')]; d['mesh']=d.get('mesh','').replace(sys.argv[2],''); json.dump(d,open(sys.argv[1],'w'),sort_keys=True)" "$r" "$o/"
  done
}
# KEEP_OLD=1 reuses WORK_DIR/old from an earlier run of the same old binary.
if [ "${KEEP_OLD:-0}" = 1 ] && [ -d "$work/old" ]; then
  echo "compare: reusing $work/old"
else
  rm -rf "$work/old"
  echo "compare: running the old binary ($old)"; run_cases "$old" "$work/old"
fi
rm -rf "$work/new"
echo "compare: running the new binary ($new)"; run_cases "$new" "$work/new"
n=$(cd "$work/old" && find . -type f | wc -l)
if diff -r "$work/old" "$work/new" >/dev/null; then
  echo "compare: all $n files bit-identical ($(du -sh "$work/old" | cut -f1)); outputs in $work"
else
  diff -rq "$work/old" "$work/new" || true
  echo "compare: outputs differ (see above); outputs in $work"
  exit 1
fi
