# Shared by the shell benchmarks (sourced, not run).

# best RUNS COMMAND...: the best wall time of COMMAND over RUNS runs, in seconds (output discarded).
best() {
  local runs="$1" b=999999 t s e
  shift
  for _ in $(seq "$runs"); do
    s=$(date +%s.%N)
    "$@" >/dev/null 2>&1
    e=$(date +%s.%N)
    t=$(echo "$e - $s" | bc -l)
    if (( $(echo "$t < $b" | bc -l) )); then b=$t; fi
  done
  echo "$b"
}
