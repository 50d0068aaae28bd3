#!/usr/bin/env bash
# `make fuzz`: runs each libFuzzer target of BUILD_DIR (the sanitizer build) for SECONDS, one after
# another, starting from its committed corpus (tests/fuzz/corpus/<target>/, read only). New
# interesting inputs go to OUT/<target>/corpus, crashing, leaking or slow inputs to
# OUT/<target>/findings/ (OUT: $FUZZ_OUT, default BUILD_DIR/fuzz-out). Exits 1 if any target found
# something. FUZZ_SEED: libFuzzer's -seed (default 0: a random one each run; CI gives 1, so that it
# replays the same mutations on the same corpus and binary). FUZZ_RUNS: also stop each target after
# that many inputs (libFuzzer's -runs; CI gives 20000, so that the count, not the clock, ends a run and
# a run repeats; SECONDS is then the bound for a slow machine, and reaching it is said). Repeating
# also needs the addresses fixed, since libFuzzer's compare tracing records pointers: the targets run
# under `setarch -R` (no address randomisation), and with -reload=0 (no timed corpus re-reads).
# Usage: tests/fuzz/run.sh BUILD_DIR SECONDS [TARGET...]   (default: every target with a corpus)
set -uo pipefail
build=$(cd "$1" && pwd) seconds=$2
shift 2
here=$(cd "$(dirname "$0")" && pwd)
out=${FUZZ_OUT:-$build/fuzz-out}
seed=${FUZZ_SEED:-0}
runs=${FUZZ_RUNS:-}
no_aslr=""
if setarch -R true 2>/dev/null; then no_aslr="setarch -R"; fi
targets=("$@")
if [ ${#targets[@]} -eq 0 ]; then
  for d in "$here"/corpus/*/; do targets+=("$(basename "$d")"); done
fi
# shellcheck source=/dev/null
source "$build/sanitizer.env"
failed=()
for t in "${targets[@]}"; do
  mkdir -p "$out/$t/corpus" "$out/$t/findings"
  echo "fuzz: $t for ${seconds}s (new inputs: $out/$t/corpus, findings: $out/$t/findings)"
  # -rss_limit_mb: a >2 GiB process (or single allocation) is a finding; -timeout: so is a 10 s input.
  if ! $no_aslr "$build/fuzz/$t" -max_total_time="$seconds" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 -seed="$seed" -reload=0 \
      ${runs:+-runs="$runs"} -artifact_prefix="$out/$t/findings/" "$out/$t/corpus" "$here/corpus/$t" >"$out/$t/log.txt" 2>&1; then
    failed+=("$t")
    grep -E "ERROR|SUMMARY|runtime error|Test unit written" "$out/$t/log.txt" | head -20
  fi
  grep -E "^stat::number_of_executed_units|^stat::new_units_added|^#[0-9]+ +DONE" "$out/$t/log.txt" | tr '\n' ' '
  echo
  executed=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$t/log.txt")
  if [ -n "$runs" ] && [ -n "$executed" ] && [ "$executed" -lt "$runs" ]; then
    echo "fuzz: $t reached the ${seconds}s bound after $executed of $runs inputs; this run will not repeat exactly"
  fi
done
if [ ${#failed[@]} -gt 0 ]; then
  echo "fuzz: findings in ${failed[*]} (inputs and logs under $out)"
  exit 1
fi
echo "fuzz: ${#targets[@]} targets, ${seconds}s each, no findings"
