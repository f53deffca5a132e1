#!/usr/bin/env bash
# Many-shape conversion (docs/gltf.md, "Speed"): generated scenes of N separate 121-point shapes
# (an 11 x 11 grid each, in its own Transform and Appearance, all using one Material, as KiCad
# parts are written) for N = 500, 1000, 2000, 4000, converted by `iface convert`. Prints CPU
# (user + system) and wall seconds, peak memory and the cost per shape, and the growth ratio the
# performance target is about: the per-shape CPU cost at 4000 over the per-shape cost at 1000
# (linear time gives 1.0; the target is at most 1.5). In the same run, the same files with
# --meshopt, gltfpack -cc of the plain output (the size reference) and Blender 3.4 (its X3D
# importer and glTF exporter; not installed by the setup): the ratios of the targets, Blender CPU
# over iface CPU (>= 50) and --meshopt size over gltfpack's (<= 1.2). Each size and tool is run
# RUNS times interleaved with the others (the machine is shared), and the best CPU time is kept.
#
# usage: bench/shapes_bench.sh [RUNS]    (default 3)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
runs="${1:-3}"
case "$runs" in -h|--help) sed -n '2,13p' "$0"; exit 0 ;; esac
tmp="$build/bench-tmp/shapes"
mkdir -p "$tmp"
sizes=(500 1000 2000 4000)

# The generated scenes (written once; deterministic).
gen() {
  python3 - "$1" "$2" <<'PY'
import sys
n, path = int(sys.argv[1]), sys.argv[2]
idx = " ".join(f"{y*11+x} {y*11+x+1} {(y+1)*11+x+1} {(y+1)*11+x} -1" for y in range(10) for x in range(10))
with open(path, "w") as out:
    out.write("#VRML V2.0 utf8\n")
    for i in range(n):
        # A different offset per shape in its points too, so that no two meshes are equal.
        mat = "DEF M Material { diffuseColor 0.8 0.2 0.2 }" if i == 0 else "USE M"
        p = " ".join(f"{x * 0.1:.1f} {y * 0.1:.1f} {i * 0.001:.3f}" for y in range(11) for x in range(11))
        out.write(f"Transform {{ translation {i % 100} {i // 100} 0 children Shape {{ appearance Appearance "
                  f"{{ material {mat} }} geometry IndexedFaceSet {{ coord Coordinate {{ point [ {p} ] }} "
                  f"coordIndex [ {idx} ] }} }} }}\n")
PY
}
for n in "${sizes[@]}"; do [ -s "$tmp/s$n.wrl" ] || gen "$n" "$tmp/s$n.wrl"; done

have_blender=0
command -v blender >/dev/null 2>&1 && have_blender=1
have_gltfpack=0
command -v gltfpack >/dev/null 2>&1 && have_gltfpack=1

# run KEY COMMAND...: one run; keeps the best CPU and wall time under KEY (bench/rusage.py: to the
# microsecond) and, for iface, the peak memory (GNU time).
declare -A best_cpu best_wall peak
run() {
  local key="$1" c w
  shift
  python3 "$root/bench/rusage.py" "$tmp/time" "$@" 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  read -r c w < "$tmp/time"
  if (( $(echo "$c < ${best_cpu[$key]:-999999}" | bc -l) )); then best_cpu[$key]=$c; fi
  if (( $(echo "$w < ${best_wall[$key]:-999999}" | bc -l) )); then best_wall[$key]=$w; fi
}
for n in "${sizes[@]}"; do peak[$n]=0; done
for r in $(seq "$runs"); do
  for n in "${sizes[@]}"; do
    [ -t 2 ] && printf '\rrun %d/%d, %d shapes   ' "$r" "$runs" "$n" >&2
    run "$n" "$build/bin/iface" convert "$tmp/s$n.wrl" -o "$tmp/s$n.glb"
    run "$n,meshopt" "$build/bin/iface" convert "$tmp/s$n.wrl" --meshopt -o "$tmp/s$n-meshopt.glb"
    [ "$have_gltfpack" = 1 ] && run "$n,gltfpack" gltfpack -cc -i "$tmp/s$n.glb" -o "$tmp/s$n-gltfpack.glb"
    [ "$have_blender" = 1 ] && run "$n,blender" blender -b -noaudio -P "$root/bench/blender_convert.py" -- "$tmp/s$n.wrl" "$tmp/s$n-blender.glb"
    /usr/bin/time -f "%M" -o "$tmp/time" "$build/bin/iface" convert "$tmp/s$n.wrl" -o "$tmp/s$n.glb" >/dev/null 2>&1
    m=$(cat "$tmp/time")
    if [ "$m" -gt "${peak[$n]}" ]; then peak[$n]=$m; fi
  done
done
[ -t 2 ] && printf '\r%40s\r' '' >&2
size() { stat -c %s "$1" 2>/dev/null || echo 0; }
for n in "${sizes[@]}"; do
  printf '%5d shapes: cpu %7.4f s  wall %7.4f s  peak %6.1f MB  %7.1f us CPU per shape  glb %d bytes\n' "$n" \
    "${best_cpu[$n]}" "${best_wall[$n]}" "$(echo "${peak[$n]} / 1024" | bc -l)" \
    "$(echo "${best_cpu[$n]} * 1000000 / $n" | bc -l)" "$(size "$tmp/s$n.glb")"
  printf '       --meshopt cpu %7.4f s  %d bytes' "${best_cpu[$n,meshopt]}" "$(size "$tmp/s$n-meshopt.glb")"
  if [ "$have_gltfpack" = 1 ]; then
    printf ';  gltfpack -cc of plain %d bytes: --meshopt / gltfpack %.3f (target <= 1.2)' "$(size "$tmp/s$n-gltfpack.glb")" \
      "$(echo "$(size "$tmp/s$n-meshopt.glb") / $(size "$tmp/s$n-gltfpack.glb")" | bc -l)"
  fi
  echo
  if [ "$have_blender" = 1 ]; then
    printf '       Blender cpu %7.3f s: Blender CPU / iface CPU plain %.1fx, --meshopt %.1fx (target >= 50)\n' \
      "${best_cpu[$n,blender]}" "$(echo "${best_cpu[$n,blender]} / ${best_cpu[$n]}" | bc -l)" \
      "$(echo "${best_cpu[$n,blender]} / ${best_cpu[$n,meshopt]}" | bc -l)"
  fi
done
[ "$have_blender" = 1 ] || echo "blender is not installed (apt-get install blender python3-numpy): the time comparison is skipped"
growth=$(echo "(${best_cpu[4000]} / 4000) / (${best_cpu[1000]} / 1000)" | bc -l)
if (( $(echo "$growth <= 1.5" | bc -l) )); then verdict=ok; else verdict="ABOVE TARGET"; fi
printf 'per-shape CPU cost, 4000 shapes over 1000: %.2f (target <= 1.5): %s\n' "$growth" "$verdict"
