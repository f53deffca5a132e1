#!/usr/bin/env bash
# Parse benchmark against a peer reader (issue: VRML97 foundation, performance): the generated
# 200,000-vertex, 11 MB IndexedFaceSet and the largest corpus file read by `iface check` and, side
# by side in the same run, by Castle Game Engine's tovrmlx3d (Debian `view3dscene`, which the setup
# installs for the tests). Both are whole programs reading a file from disk, so start-up counts on
# both sides; bench/parse_bench measures the parser alone. Prints both times and the ratio.
#
# usage: bench/parse_peers.sh [RUNS]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
runs="${1:-3}"
tmp="$build/bench-tmp"
mkdir -p "$tmp"
"$build/bin/parse_bench" --write-big "$tmp/big.wrl" >/dev/null

source "$root/bench/lib.sh"

files=("$tmp/big.wrl")
kicad="$root/../shared/corpus/kicad-packages3d"
if [ -d "$kicad" ]; then
  largest=$(find "$kicad" -name '*.wrl' -printf '%s %p\n' | sort -n | tail -1 | cut -d' ' -f2-)
  [ -n "$largest" ] && files+=("$largest")
fi
for f in "${files[@]}"; do
  size=$(stat -c %s "$f")
  ours=$(best "$runs" "$build/bin/iface" check "$f")
  printf '%s (%s bytes)\n  iface check: %.3f s (best of %s)\n' "$(basename "$f")" "$size" "$ours" "$runs"
  if command -v tovrmlx3d >/dev/null 2>&1; then
    theirs=$(best "$runs" tovrmlx3d "$f")
    printf '  tovrmlx3d:   %.3f s (best of %s)\n  ratio: iface is %.1fx faster\n' "$theirs" "$runs" \
      "$(echo "$theirs / $ours" | bc -l)"
  else
    echo "  tovrmlx3d is not installed (apt-get install view3dscene): the comparison is skipped"
  fi
done
