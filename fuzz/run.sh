#!/usr/bin/env bash
# Runs libFuzzer targets one at a time, each for a bounded time, on a copy of
# its corpus (the committed corpus is never written to).
#   usage: fuzz/run.sh BUILD_DIR SECONDS [TARGET...]    (default: every target)
# BUILD_DIR is a build configured with -DULTRON_FUZZ=ON (CC=clang CXX=clang++)
# whose `ultron_fuzzers` target is built; its fuzz/targets.txt lists the
# targets. Work files go to ${ULTRON_FUZZ_WORK:-BUILD_DIR/fuzz-work}/<target>/:
# corpus/ (what the run added), crash-*/leak-*/timeout-*/oom-* artifacts, and
# log.txt. Extra libFuzzer flags can be given in ULTRON_FUZZ_FLAGS.
# Prints one line per target: executions, execs/s, cov, ft, corpus, result.
# Exits 1 when any target found something.
set -euo pipefail
build=${1:?usage: fuzz/run.sh BUILD_DIR SECONDS [TARGET...]}
seconds=${2:?usage: fuzz/run.sh BUILD_DIR SECONDS [TARGET...]}
shift 2
build=$(cd "$build" && pwd)
manifest=$build/fuzz/targets.txt
[ -f "$manifest" ] || { echo "fuzz/run.sh: $manifest missing: configure $build with -DULTRON_FUZZ=ON" >&2; exit 1; }
work_root=${ULTRON_FUZZ_WORK:-$build/fuzz-work}
status=0
while read -r name binary corpus dict; do
  case "$name" in '#'*|'') continue ;; esac
  if [ $# -gt 0 ]; then
    wanted=0
    for t in "$@"; do [ "$t" = "$name" ] && wanted=1; done
    [ $wanted = 1 ] || continue
  fi
  [ -x "$binary" ] || { echo "fuzz/run.sh: $binary is not built (cmake --build $build --target ultron_fuzzers)" >&2; exit 1; }
  work=$work_root/$name
  rm -rf "$work" && mkdir -p "$work/corpus"
  cp "$corpus"/* "$work/corpus/"
  flags=(-max_total_time="$seconds" -timeout=25 -rss_limit_mb=2048 -print_final_stats=1
         -artifact_prefix="$work/")
  [ "$dict" != "-" ] && flags+=(-dict="$dict")
  # shellcheck disable=SC2206
  flags+=(${ULTRON_FUZZ_FLAGS:-})
  start=$(date +%s)
  if "$binary" "${flags[@]}" "$work/corpus" > "$work/log.txt" 2>&1; then result=ok; else result="FINDING (see $work/log.txt)"; status=1; fi
  elapsed=$(( $(date +%s) - start ))
  # The last status line carries cov/ft/corpus; the final stats the executions.
  last=$(grep -E '^#[0-9]+' "$work/log.txt" | tail -1 || true)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/log.txt" | tail -1)
  rate=$(sed -n 's/^stat::average_exec_per_sec: *//p' "$work/log.txt" | tail -1)
  cov=$(echo "$last" | sed -n 's/.* cov: \([0-9]*\).*/\1/p')
  ft=$(echo "$last" | sed -n 's/.* ft: \([0-9]*\).*/\1/p')
  units=$(echo "$last" | sed -n 's/.* corp: \([0-9]*\/[0-9a-zA-Z]*\).*/\1/p')
  printf 'fuzz %-17s %4ss  execs %-10s %6s/s  cov %-5s ft %-6s corpus %-12s %s\n' "$name" "$elapsed" "${execs:-?}" \
    "${rate:-?}" "${cov:-?}" "${ft:-?}" "${units:-?}" "$result"
  if [ "$result" != ok ]; then
    grep -E 'ERROR|fuzz check failed|SUMMARY|Test unit written' "$work/log.txt" | head -5 | sed 's/^/    /'
  fi
done < "$manifest"
exit $status
