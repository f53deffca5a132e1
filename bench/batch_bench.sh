#!/usr/bin/env bash
# Batch conversion benchmark (issue: legacy content, whole trees): a tree of 1,000 files (the
# corpus's VRML97 and VRML 1.0 files repeated through symbolic links, and 10 broken files)
# converted by `iface convert DIR -o OUTDIR` at -j 1 and at -j 2, from an empty OUTDIR each time.
# Prints files/s and input MB/s, wall and CPU time, and the -j 2 speed-up measured in the same run.
#
# usage: bench/batch_bench.sh [FILES]   (IFACE_SHARED_DIR: the shared material, default ../shared)
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${IFACE_BUILD:-$root/build}"
files="${1:-1000}"
corpus="${IFACE_SHARED_DIR:-$root/../shared}/corpus"
tmp="$build/bench-tmp/batch"
rm -rf "$tmp"
mkdir -p "$tmp/in"
[ -d "$corpus" ] || { echo "../shared/corpus is absent: nothing to benchmark"; exit 0; }

# Sources: corpus files up to 200 KB (the big generated meshes would dominate the time).
mapfile -t sources < <(awk -F'\t' 'NR > 1 && $2 < 200000 {print $1}' "$corpus/MANIFEST.tsv")
broken=10
for ((i = 0; i < files - broken; i++)); do
  src="${sources[$((i % ${#sources[@]}))]}"
  d="$tmp/in/d$((i % 20))/e$((i % 13))"
  mkdir -p "$d"
  case "$src" in *.gz) ext=wrl.gz ;; *) ext=wrl ;; esac
  ln -s "$corpus/$src" "$d/f$i.$ext"
done
for ((i = 0; i < broken; i++)); do printf '#VRML V2.0 utf8\nGroup { children [ Box {\n' > "$tmp/in/broken$i.wrl"; done
bytes=$(find -L "$tmp/in" -type f -printf '%s\n' | awk '{s += $1} END {print s}')

# Children's CPU time so far (user + system, seconds): the second line of bash's `times`, run in
# this shell (a command substitution would report its own subshell's children).
child_cpu() {
  times > "$tmp/times"
  tail -1 "$tmp/times" | python3 -c "
import re, sys
print(sum(int(m) * 60 + float(s) for m, s in re.findall(r'(\d+)m([\d.]+)s', sys.stdin.read())))"
}

printf 'tree: %d files, %.1f MB of VRML (%d broken)\n' "$files" "$(echo "$bytes / 1000000" | bc -l)" "$broken"
for j in 1 2; do
  rm -rf "$tmp/out$j"
  child_cpu > "$tmp/c0"
  s=$(date +%s.%N)
  "$build/bin/iface" convert "$tmp/in" -o "$tmp/out$j" -j "$j" >/dev/null 2>&1 || true
  e=$(date +%s.%N)
  child_cpu > "$tmp/c1"
  wall=$(echo "$e - $s" | bc -l)
  cpu=$(echo "$(cat "$tmp/c1") - $(cat "$tmp/c0")" | bc -l)
  ok=$(grep -c '"status": "ok"' "$tmp/out$j/report.jsonl" || true)
  printf -- '-j %d: %6.2f s wall, %6.2f s CPU; %6.1f files/s, %5.2f MB/s (%d converted)\n' "$j" "$wall" "$cpu" \
    "$(echo "$files / $wall" | bc -l)" "$(echo "$bytes / 1000000 / $wall" | bc -l)" "$ok"
  eval "wall$j=$wall"
done
printf 'speed-up of -j 2 over -j 1: %.2fx (2 cores: at most 2x)\n' "$(echo "$wall1 / $wall2" | bc -l)"
