#!/usr/bin/env bash
# Render memory (docs/render.md, step 3): a generated grid of N x N points as one IndexedFaceSet
# of quads with creaseAngle 1 (N = 1450: 2.1 million points and quads, about 127 MB of text),
# drawn by `iface render`. Prints the file size, the peak resident memory and CPU/wall time of
# the render (best of RUNS), the peak against the file size (target <= 2), and, measured in the
# same run, the peak of `iface check` on the same file (the parsed scene alone) as the baseline.
#
# usage: bench/render_bench.sh [RUNS] [N]    (default 3 runs, N = 1450)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
runs="${1:-3}"
n="${2:-1450}"
case "$runs" in -h|--help) sed -n '2,8p' "$0"; exit 0 ;; esac
tmp="$build/bench-tmp/render"
mkdir -p "$tmp"
wrl="$tmp/grid$n.wrl"
if [ ! -s "$wrl" ]; then
  [ -t 2 ] && echo "render_bench: writing the ${n}x$n grid" >&2
  python3 - "$n" "$wrl.tmp" <<'PY'
import sys
n = int(sys.argv[1])
with open(sys.argv[2], "w") as f:
    f.write("#VRML V2.0 utf8\nShape { appearance Appearance { material Material {} }\n")
    f.write(" geometry IndexedFaceSet { creaseAngle 1 coord Coordinate { point [\n")
    for j in range(n):
        y = j / (n - 1)
        f.write(",\n".join(f"{i / (n - 1):.6f} {y:.6f} {0.05 * ((i * 7 + j * 13) % 17) / 17:.6f}" for i in range(n)))
        f.write(",\n" if j + 1 < n else "\n")
    f.write("] }\n coordIndex [\n")
    for j in range(n - 1):
        f.write("\n".join(f"{j * n + i} {j * n + i + 1} {(j + 1) * n + i + 1} {(j + 1) * n + i} -1" for i in range(n - 1)))
        f.write("\n")
    f.write("] } }\n")
PY
  mv "$wrl.tmp" "$wrl"
fi
size=$(stat -c %s "$wrl")
# peak OUT_VAR COMMAND...: best-of-RUNS "cpu wall peak_kb" of COMMAND (GNU time for the peak).
measure() {
  local var="$1" best_cpu=999999 best_wall=999999 best_peak=999999999 u s e m
  shift
  for _ in $(seq "$runs"); do
    /usr/bin/time -f "%U %S %e %M" -o "$tmp/time" "$@" >/dev/null 2>"$tmp/err" || { tail -3 "$tmp/err" >&2; return 1; }
    read -r u s e m < "$tmp/time"
    c=$(echo "$u + $s" | bc -l)
    (( $(echo "$c < $best_cpu" | bc -l) )) && best_cpu=$c
    (( $(echo "$e < $best_wall" | bc -l) )) && best_wall=$e
    (( m < best_peak )) && best_peak=$m
  done
  printf -v "$var" '%s %s %s' "$best_cpu" "$best_wall" "$best_peak"
}
measure check "$build/bin/iface" check "$wrl"
measure render "$build/bin/iface" render "$wrl" -o "$tmp/grid.png"
read -r cc cw cm <<< "$check"
read -r rc rw rm <<< "$render"
printf 'grid %dx%d: %.1f MB of VRML\n' "$n" "$n" "$(echo "$size / 1000000" | bc -l)"
printf '  iface check   cpu %7.2f s  wall %7.2f s  peak %7.1f MB  (the parsed scene)\n' "$cc" "$cw" "$(echo "$cm / 1000" | bc -l)"
printf '  iface render  cpu %7.2f s  wall %7.2f s  peak %7.1f MB\n' "$rc" "$rw" "$(echo "$rm / 1000" | bc -l)"
printf '  render peak / file size: %.2f (target <= 2); render peak / check peak: %.2f\n' \
  "$(echo "$rm * 1024 / $size" | bc -l)" "$(echo "$rm / $cm" | bc -l)"
