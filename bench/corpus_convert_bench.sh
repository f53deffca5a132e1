#!/usr/bin/env bash
# Conversion of the largest real files (docs/gltf.md, "Compression"): the three largest .wrl files
# of ../shared/corpus, each converted by `iface convert` (plain and --meshopt) and, in the same run,
# by the peers: gltfpack -cc on iface's plain output (the size reference: meshoptimizer's own
# packer, which also joins static meshes) and Blender 3.4 (its X3D/VRML importer and glTF exporter,
# as a user converting by hand would; Debian `blender python3-numpy`, not installed by the setup).
# Prints CPU time (user + system, the verdict: the machines are shared) and wall time, best of RUNS
# interleaved, the sizes, and the ratios the performance targets are about: iface CPU time against
# Blender's (target >= 50x) and the --meshopt size against gltfpack's (target <= 1.2x).
#
# usage: bench/corpus_convert_bench.sh [RUNS] [--shared DIR]    (default 3 runs, ../shared)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
runs=3
shared="$root/../shared"
while [ $# -gt 0 ]; do
  case "$1" in
    -h|--help) sed -n '2,11p' "$0"; exit 0 ;;
    --shared) shared="$2"; shift 2 ;;
    *) runs="$1"; shift ;;
  esac
done
[ -d "$shared/corpus" ] || { echo "corpus_convert_bench: no corpus at $shared/corpus" >&2; exit 1; }
tmp="$build/bench-tmp/corpus"
mkdir -p "$tmp"
mapfile -t files < <(find "$shared/corpus" -name '*.wrl' -printf '%s\t%p\n' | sort -rn | head -3 | cut -f2)
have_blender=0
command -v blender >/dev/null 2>&1 && have_blender=1

# cpu_wall OUT_VAR COMMAND...: runs COMMAND once; sets OUT_VAR to "cpu wall" seconds (to the
# microsecond: bench/rusage.py).
cpu_wall() {
  local var="$1"
  shift
  python3 "$root/bench/rusage.py" "$tmp/time" "$@" 2>"$tmp/err" || { tail -3 "$tmp/err" >&2; return 1; }
  local c e
  read -r c e < "$tmp/time"
  printf -v "$var" '%s %s' "$c" "$e"
}
min() { if (( $(echo "$1 < $2" | bc -l) )); then echo "$1"; else echo "$2"; fi; }

declare -A cpu wall
for f in "${files[@]}"; do
  for tool in plain meshopt gltfpack blender; do cpu[$f,$tool]=999999; wall[$f,$tool]=999999; done
done
for r in $(seq "$runs"); do
  for f in "${files[@]}"; do
    n=$(basename "$f" .wrl)
    [ -t 2 ] && printf '\rrun %d/%d: %-60.60s' "$r" "$runs" "$n" >&2
    for tool in plain meshopt gltfpack blender; do
      case $tool in
        plain) cpu_wall t "$build/bin/iface" convert "$f" -o "$tmp/$n.glb" -q ;;
        meshopt) cpu_wall t "$build/bin/iface" convert "$f" --meshopt -o "$tmp/$n-meshopt.glb" -q ;;
        gltfpack) cpu_wall t gltfpack -cc -i "$tmp/$n.glb" -o "$tmp/$n-gltfpack.glb" ;;
        blender)
          [ "$have_blender" = 1 ] || continue
          cpu_wall t blender -b -noaudio -P "$root/bench/blender_convert.py" -- "$f" "$tmp/$n-blender.glb" ;;
      esac
      read -r c w <<< "$t"
      cpu[$f,$tool]=$(min "$c" "${cpu[$f,$tool]}")
      wall[$f,$tool]=$(min "$w" "${wall[$f,$tool]}")
    done
  done
done
[ -t 2 ] && printf '\r%80s\r' '' >&2
size() { stat -c %s "$1" 2>/dev/null || echo 0; }
for f in "${files[@]}"; do
  n=$(basename "$f" .wrl)
  printf '%s (%.1f MB)\n' "$n" "$(echo "$(size "$f") / 1000000" | bc -l)"
  for tool in plain meshopt gltfpack blender; do
    case $tool in plain) out="$tmp/$n.glb" ;; meshopt) out="$tmp/$n-meshopt.glb" ;; *) out="$tmp/$n-$tool.glb" ;; esac
    [ "$tool" = blender ] && [ "$have_blender" = 0 ] && continue
    label=$tool
    [ "$tool" = gltfpack ] && label="gltfpack -cc (of plain)"
    printf '  %-24s cpu %8.4f s  wall %8.4f s  %9d bytes\n' "$label" "${cpu[$f,$tool]}" "${wall[$f,$tool]}" "$(size "$out")"
  done
  printf '  --meshopt size / gltfpack -cc: %.3f (target <= 1.2)\n' \
    "$(echo "$(size "$tmp/$n-meshopt.glb") / $(size "$tmp/$n-gltfpack.glb")" | bc -l)"
  if [ "$have_blender" = 1 ]; then
    printf '  Blender CPU / iface CPU: plain %.1fx, --meshopt %.1fx (target >= 50)\n' \
      "$(echo "${cpu[$f,blender]} / ${cpu[$f,plain]}" | bc -l)" "$(echo "${cpu[$f,blender]} / ${cpu[$f,meshopt]}" | bc -l)"
  else
    echo "  blender is not installed (apt-get install blender python3-numpy): the time comparison is skipped"
  fi
done
