#!/usr/bin/env bash
# Lip sync speed: seconds of processing per second of audio (the real-time factor, CPU time on one
# core) with and without a transcript, on a 30 s recording espeak-ng makes now; wall time and
# peak memory too. Target: a real-time factor of 0.2 or less (five times faster than real time).
# The baseline measured in the same run is decoding the audio alone (`iface lipsync` on a cue
# file costs nothing; sox reading and resampling the WAV is the floor).
#   bench/lipsync_bench.sh [BUILD_DIR]
set -euo pipefail
root="$(cd "$(dirname "$0")/.." && pwd)"
build="${1:-${IFACE_BUILD:-$root/build}}"
iface="$build/bin/iface"
for tool in espeak-ng sox soxi taskset /usr/bin/time; do
  command -v "$tool" >/dev/null || { echo "lipsync_bench: $tool is missing (scripts/setup installs it)" >&2; exit 1; }
done
tmp="$(mktemp -d)"
trap 'rm -rf "$tmp"' EXIT

# About 75 words at 150 words per minute: 30 s of speech.
text="It was a bright cold day in April, and the clocks were striking thirteen. The hallway smelt of
boiled cabbage and old rag mats. At one end of it a coloured poster, too large for indoor display,
had been tacked to the wall. It depicted simply an enormous face, more than a metre wide: the face
of a man of about forty-five, with a heavy black moustache and ruggedly handsome features. He
walked to the window and looked out over the quiet grey city for a long while."
printf '%s\n' "$text" > "$tmp/t.txt"
espeak-ng -v en-us -s 150 -w "$tmp/a.wav" -f "$tmp/t.txt"
secs=$(soxi -D "$tmp/a.wav")

# measure NAME COMMAND...: CPU (user+sys) and wall seconds and peak memory, pinned to one core.
measure() {
  local name="$1"; shift
  taskset -c 0 /usr/bin/time -f "%U %S %e %M" -o "$tmp/time" "$@" >/dev/null 2>"$tmp/err" || { cat "$tmp/err" >&2; exit 1; }
  read -r u s e m < "$tmp/time"
  local cpu; cpu=$(echo "$u + $s" | bc -l)
  printf '%-26s cpu %6.2f s  wall %6.2f s  real-time factor %5.3f  peak %6.1f MB\n' "$name" "$cpu" "$e" \
    "$(echo "$cpu / $secs" | bc -l)" "$(echo "$m / 1024" | bc -l)"
  echo "$cpu"  > "$tmp/$name.cpu"
}

printf 'lipsync_bench: %.1f s of speech (espeak-ng), one core\n' "$secs"
measure "baseline (sox decode)" sox "$tmp/a.wav" -r 16000 "$tmp/b.wav"
measure "recognition" "$iface" lipsync "$tmp/a.wav" -o "$tmp/r.act" --quiet
measure "alignment (transcript)" "$iface" lipsync "$tmp/a.wav" --text "$tmp/t.txt" -o "$tmp/a.act" --quiet
for n in recognition "alignment (transcript)"; do
  rtf=$(echo "$(cat "$tmp/$n.cpu") / $secs" | bc -l)
  if (( $(echo "$rtf <= 0.2" | bc -l) )); then verdict=ok; else verdict="ABOVE TARGET"; fi
  printf '%-26s real-time factor %.3f (target <= 0.2): %s\n' "$n" "$rtf" "$verdict"
done
