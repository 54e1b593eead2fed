#!/usr/bin/env bash
# The peer benchmark, both sides in one run on the same inputs, then the ratio table.
#   bash bench/run.sh            geometry ops: ours against Open3D, libigl, SciPy, trimesh, OpenCV
#   bash bench/run.sh --cloth    the drape: ours against Blender's cloth and Newton's VBD/XPBD,
#                                on MakeHuman's T-shirt dressed on its body (tests/data)
# Builds our benchmark binary (perf profile), makes the peers' Python environment and the inputs
# when missing (bench/peers/setup_venv.sh, make_inputs.py: deterministic, checked by sha256).
# THREADS (default 1) sets the threads of both sides; the figures in README.md are one core.
set -euo pipefail
cd "$(dirname "$0")/.."
CACHE="${XDG_CACHE_HOME:-$HOME/.cache}/hakka-peerbench"
VENV="${VENV:-$CACHE/venv}"
IN="${IN:-$CACHE/inputs}"
OUT="${OUT:-$CACHE/results}"
THREADS="${THREADS:-1}"
mkdir -p "$OUT"
echo "== our benchmark binary (perf profile)" >&2
cargo build --profile perf --no-default-features --features rig --bin hakka-museum >&2
BIN="${CARGO_TARGET_DIR:-target}/perf/hakka-museum"
if [ "${1:-}" = "--cloth" ]; then
  # A venv of its own: bpy wants numpy 1, the geometry peers numpy 2.
  VENV="${VENV_CLOTH:-$CACHE/venv-cloth}"
  [ -x "$VENV/bin/python" ] || python3 -m venv "$VENV"
  "$VENV/bin/python" -c "import bpy, newton" 2>/dev/null \
    || "$VENV/bin/pip" install -q bpy newton warp-lang >&2 || true
  DATA=tests/data
  BODY="$DATA/bodies/makehuman_hm08/derived/hm08_male_young.obj"
  SHIRT="$DATA/garments/makehuman/fitted/male_casualsuit06__top__on_hm08_male_young.obj"
  # Both sides start from the same dressed shirt (ours dresses it; the peers read that file).
  HAKKA_THREADS="$THREADS" "$BIN" dress --body "$BODY" --garment "$SHIRT" --out "$OUT/shirt-dressed.glb" >&2
  "$BIN" convert "$OUT/shirt-dressed.glb" "$OUT/shirt-dressed.obj" >&2
  "$BIN" convert "$BODY" "$OUT/body.obj" >&2
  echo "== ours" >&2
  HAKKA_THREADS="$THREADS" taskset -c 0 "$BIN" drape --body "$OUT/body.obj" --garment "$OUT/shirt-dressed.obj" \
    --out "$OUT/shirt-draped.obj" --seconds 1 --json > "$OUT/cloth-ours.json"
  echo "== peers (each skipped in a JSON line when its package is missing)" >&2
  taskset -c 0 "$VENV/bin/python" bench/peers/cloth_peer.py --body "$OUT/body.obj" \
    --garment "$OUT/shirt-dressed.obj" --frames 60 --fps 60 > "$OUT/cloth-peers.jsonl" || true
  python3 - "$OUT/cloth-ours.json" "$OUT/cloth-peers.jsonl" <<'PY'
import json, sys
ours = json.load(open(sys.argv[1]))
rows = [("ours (fit::drape)", ours["vertices"], ours["ms_per_frame"]["median"], ours["vertices_inside_after"], ours["stretch_pct"]["mean"])]
for line in open(sys.argv[2]):
    try:
        p = json.loads(line)
    except ValueError:
        continue
    if p.get("skipped") or "ms_per_frame" not in p:
        print(f"{p.get('peer')}: skipped ({p.get('skipped') or p.get('error')})")
        continue
    rows.append((p["peer"], p["vertices"], p["ms_per_frame"], p["inside_body"], p.get("stretch_mean_pct", float("nan"))))
print(f"{'peer':24} {'vertices':>8} {'ms/frame':>9} {'inside':>7} {'stretch %':>9} {'ours faster':>11}")
for name, n, ms, inside, st in rows:
    print(f"{name:24} {n:8d} {ms:9.1f} {inside:7d} {st:9.2f} {ms / rows[0][2]:10.1f}x")
PY
  exit 0
fi
# open3d's wheel links libusb-1.0 (Debian: libusb-1.0-0).
if ! dpkg-query -W -f='${Status}' libusb-1.0-0 2>/dev/null | grep -q "install ok installed"; then
  SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
  DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -qq libusb-1.0-0 >&2
fi
[ -x "$VENV/bin/python" ] && "$VENV/bin/python" -c "import open3d" 2>/dev/null || VENV="$VENV" bash bench/peers/setup_venv.sh >&2
[ -f "$IN/meta.json" ] || "$VENV/bin/python" bench/peers/make_inputs.py "$IN" >&2
echo "== peers" >&2
"$VENV/bin/python" bench/peers/bench_peers.py "$IN" --threads "$THREADS" > "$OUT/peers.jsonl"
echo "== ours" >&2
HAKKA_THREADS="$THREADS" "$BIN" bench "$IN" > "$OUT/ours.jsonl"
"$VENV/bin/python" bench/peers/compare.py "$OUT/peers.jsonl" "$OUT/ours.jsonl"
