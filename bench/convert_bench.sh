#!/usr/bin/env bash
# Conversion benchmark (issue: glTF export, performance): the generated 200,000-vertex, 11 MB
# IndexedFaceSet converted to .glb by `iface convert` and, side by side in the same run, by
# Blender 3.4 (its X3D/VRML importer, then its glTF exporter). Prints both times and the ratio.
# Blender is a peer tool for the comparison only (Debian `blender`, not installed by the setup):
# without it only iface is timed.
#
# usage: bench/convert_bench.sh [RUNS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
runs="${1:-3}"
tmp="$build/bench-tmp"
mkdir -p "$tmp"
"$build/bin/parse_bench" --write-big "$tmp/big.wrl" >/dev/null

source "$root/bench/lib.sh"

ours=$(best "$runs" "$build/bin/iface" convert "$tmp/big.wrl" -o "$tmp/big.glb")
printf 'iface convert: %.3f s (best of %s), %s bytes out\n' "$ours" "$runs" "$(stat -c %s "$tmp/big.glb")"
if command -v blender >/dev/null 2>&1; then
  theirs=$(best "$runs" blender -b -noaudio -P "$root/bench/blender_convert.py" -- "$tmp/big.wrl" "$tmp/big_blender.glb")
  printf 'Blender 3.4 (X3D import + glTF export): %.3f s (best of %s), %s bytes out\n' "$theirs" "$runs" \
    "$(stat -c %s "$tmp/big_blender.glb")"
  printf 'ratio: iface is %.1fx faster (target >= 50x)\n' "$(echo "$theirs / $ours" | bc -l)"
else
  echo "blender is not installed (apt-get install blender python3-numpy): the comparison is skipped"
fi
