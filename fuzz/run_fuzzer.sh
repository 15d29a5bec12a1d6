#!/usr/bin/env bash
# run_fuzzer.sh FUZZER SEEDS WORKDIR SECONDS [FLAG…]: runs a libFuzzer target for SECONDS on the seed
# corpus SEEDS (read only) and its own corpus WORKDIR/corpus (kept between runs), with the
# dictionary fuzz/dict/<name>.dict when there is one, and the inputs that found something before
# (fuzz/regressions/<name>/, read only) so that each run re-checks them first. Exits non-zero on a finding; the input is
# then in WORKDIR/artifacts/ and the log in WORKDIR/last.log. FLAGs go to libFuzzer as they are.
# Prints one summary line.
set -euo pipefail
fuzzer="$1" seeds="$2" work="$3" seconds="$4"
shift 4
here="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
name="$(basename "$seeds")"
mkdir -p "$work/corpus" "$work/artifacts"
# -timeout: one input may take 30 s. The largest legal model (a 200th-order tf, the order limit)
# is 0.2 s in Release and 7.9 s in this sanitized -O1 build (its display form: QZ, eigenvalues,
# 16 complex solves), so 10 s was too close; past 30 s is a hang or a cost that grows unbounded.
args=(-max_total_time="$seconds" -rss_limit_mb=2048 -timeout=30 -max_len=16384 -print_final_stats=1
      -artifact_prefix="$work/artifacts/")
if [ -f "$here/dict/$name.dict" ]; then args+=(-dict="$here/dict/$name.dict"); fi
args+=("$@")
rc=0
inputs=("$work/corpus" "$seeds")
if [ -d "$here/regressions/$name" ]; then inputs+=("$here/regressions/$name"); fi
"$fuzzer" "${args[@]}" "${inputs[@]}" >"$work/last.log" 2>&1 || rc=$?
# The last status line (#N … cov: … ft: … corp: …) and the final stats.
status="$(grep -E '^#[0-9]+' "$work/last.log" | tail -1 || true)"
execs="$(sed -n 's/^stat::number_of_executed_units: *//p' "$work/last.log" | tail -1)"
echo "$(basename "$fuzzer"): ${seconds} s, ${execs:-?} executions, last: ${status:-none}, corpus files: $(ls "$work/corpus" | wc -l), exit $rc"
if [ "$rc" -ne 0 ]; then
  echo "finding (exit $rc); log $work/last.log, input(s):" >&2
  ls -l "$work/artifacts" >&2
  grep -E -m5 -A30 'ERROR:|fftune fuzz finding|deadly signal|timeout|out-of-memory' "$work/last.log" | head -80 >&2
fi
exit "$rc"
