#!/usr/bin/env bash
# fftune: set-up, build, test and demo in one script (README.md). On a fresh Debian machine it
# installs every missing Debian package it needs (apt-get; as root, or through sudo).
set -euo pipefail

ROOT="$(cd "$(dirname "${BASH_SOURCE[0]}")" && pwd)"
cd "$ROOT"
JOBS="${FFTUNE_JOBS:-$(nproc 2>/dev/null || echo 2)}"

# Debian packages the build, the tests and the demo need.
PACKAGES=(
  build-essential cmake ninja-build pkg-config
  libeigen3-dev libgtest-dev libgmock-dev libbenchmark-dev
  nlohmann-json3-dev libsqlite3-dev libopencv-dev fonts-dejavu-core libmatio-dev
  libcpp-httplib-dev libspdlog-dev libcli11-dev libmstch-dev libssl-dev libarchive-dev
  curl jq chromium
  libopenblas0  # the BLAS numpy and scipy install: its threads start before main (the stop-signal test covers it)
  postgresql libpqxx-dev  # the PostgreSQL backend, and the throwaway cluster of its tests
  clang libclang-rt-14-dev  # ./fftune.sh fuzz (libclang-rt-14-dev ships libFuzzer)
  python3 python3-pip python3-setuptools python3-wheel  # clients/python: its tests, and pip install offline
  octave  # GNU Octave: the controller export's .mat in its test, and the clients/matlab tests
)

log() { printf '[fftune] %s\n' "$*" >&2; }

ensure_packages() {
  local missing=()
  for p in "${PACKAGES[@]}"; do
    dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "install ok installed" || missing+=("$p")
  done
  if [ ${#missing[@]} -eq 0 ]; then return 0; fi
  log "installing missing Debian packages: ${missing[*]}"
  local sudo=""
  if [ "$(id -u)" -ne 0 ]; then
    if command -v sudo >/dev/null 2>&1; then sudo="sudo"; else
      log "not root and no sudo: install these packages first: ${missing[*]}"; exit 1; fi
  fi
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}" >/dev/null
}

# Node.js drives the browser tests (playwright-core with Debian's Chromium; no browser download).
ensure_node_modules() {
  if ! command -v node >/dev/null 2>&1 || ! command -v npm >/dev/null 2>&1; then
    PACKAGES=(nodejs npm); ensure_packages
  fi
  if [ ! -d "$ROOT/tests/browser/node_modules/playwright-core" ]; then
    log "installing playwright-core for the browser tests (npm ci)"
    (cd "$ROOT/tests/browser" && npm ci --no-audit --no-fund --loglevel=error >/dev/null)
  fi
}

# build DIR BUILD_TYPE [extra cmake args...]
build() {
  local dir="$1" type="$2"; shift 2
  cmake -S "$ROOT" -B "$dir" -G Ninja -DCMAKE_BUILD_TYPE="$type" "$@" >/dev/null
  cmake --build "$dir" -j "$JOBS"
}

# --- PostgreSQL for the storage tests --------------------------------------------------------------
# A throwaway cluster: initdb in a fresh directory under /tmp, listening only on a Unix socket in
# that directory (no TCP port), trust authentication, durability off (fsync). The server binaries
# come from pg_config --bindir, or the newest /usr/lib/postgresql/*/bin. PostgreSQL refuses to run
# as root: as root the cluster belongs to the postgres system user (created by Debian's postgresql
# package). FFTUNE_TEST_POSTGRES holds its URL; tests/storage run their PostgreSQL instances on it
# (each test in a schema of its own) and skip them without it.

pg_bindir() {
  local dir
  dir="$(pg_config --bindir 2>/dev/null || true)"
  if [ -n "$dir" ] && [ -x "$dir/initdb" ]; then echo "$dir"; return 0; fi
  for dir in $(ls -d /usr/lib/postgresql/*/bin 2>/dev/null | sort -V -r); do
    if [ -x "$dir/initdb" ]; then echo "$dir"; return 0; fi
  done
  log "no PostgreSQL server binaries (initdb) found: install the postgresql package"
  return 1
}

# pg_as_owner CMD...: runs CMD as the owner of the test clusters (postgres when we are root; from /,
# since postgres may not enter the checkout's directory).
pg_as_owner() {
  if [ "$(id -u)" -eq 0 ]; then (cd / && runuser -u postgres -- "$@"); else "$@"; fi
}

# pg_cluster_start DIR: initializes and starts a cluster in the empty directory DIR, creates the
# database fftune_test and prints its URL.
pg_cluster_start() {
  local dir="$1" bin
  bin="$(pg_bindir)" || return 1
  if [ "$(id -u)" -eq 0 ]; then chown postgres:postgres "$dir" || return 1; fi
  chmod 700 "$dir" || return 1
  if ! pg_as_owner "$bin/initdb" -D "$dir/data" -U fftune -A trust -E UTF8 --locale=C --no-sync \
      >"$dir/initdb.log" 2>&1; then
    log "initdb failed:"; cat "$dir/initdb.log" >&2; return 1
  fi
  if ! pg_as_owner "$bin/pg_ctl" -D "$dir/data" -l "$dir/server.log" -w -t 60 \
      -o "-c listen_addresses= -k $dir -c fsync=off -c synchronous_commit=off -c full_page_writes=off -c max_connections=300" \
      start >/dev/null 2>&1; then
    log "the test PostgreSQL did not start:"; cat "$dir/server.log" >&2; return 1
  fi
  pg_as_owner "$bin/createdb" -h "$dir" -U fftune fftune_test || return 1
  echo "postgresql://fftune@/fftune_test?host=$dir"
}

# pg_cluster_stop DIR: stops the cluster in DIR (if it runs) and removes DIR.
pg_cluster_stop() {
  local dir="$1" bin
  [ -n "$dir" ] && [ -d "$dir" ] || return 0
  if [ -f "$dir/data/postmaster.pid" ] && bin="$(pg_bindir 2>/dev/null)"; then
    pg_as_owner "$bin/pg_ctl" -D "$dir/data" -m immediate -w -t 30 stop >/dev/null 2>&1 || true
  fi
  rm -rf "$dir"
}

# start_test_postgres: a cluster for this run of the tests, stopped when the script exits (on
# success, failure or interrupt); exports FFTUNE_TEST_POSTGRES.
PG_TEST_DIR=""
start_test_postgres() {
  PG_TEST_DIR="$(mktemp -d /tmp/fftune-pg-XXXXXX)"
  trap 'pg_cluster_stop "$PG_TEST_DIR"' EXIT
  trap 'exit 130' INT
  trap 'exit 143' TERM
  FFTUNE_TEST_POSTGRES="$(pg_cluster_start "$PG_TEST_DIR")"
  export FFTUNE_TEST_POSTGRES
  log "PostgreSQL for the storage tests at $FFTUNE_TEST_POSTGRES"
}

PG_STATE="$ROOT/var/pg-test.dir"

# ./fftune.sh pg-start: a cluster that outlives the script, for running storage_tests by hand.
cmd_pg_start() {
  if ! command -v pg_config >/dev/null 2>&1 && ! ls -d /usr/lib/postgresql/*/bin >/dev/null 2>&1; then
    PACKAGES=(postgresql); ensure_packages
  fi
  # A cluster left by a session whose processes were killed keeps its postmaster.pid: ask pg_ctl
  # whether the server runs, and replace a dead one with a fresh cluster.
  if [ -f "$PG_STATE" ] && pg_as_owner "$(pg_bindir)/pg_ctl" -D "$(cat "$PG_STATE")/data" status >/dev/null 2>&1; then
    log "the test PostgreSQL is already running"
  else
    if [ -f "$PG_STATE" ]; then
      log "the test PostgreSQL in $(cat "$PG_STATE") is not running; starting a fresh one"
      pg_cluster_stop "$(cat "$PG_STATE")"
      rm -f "$PG_STATE"
    fi
    mkdir -p "$ROOT/var"
    local dir; dir="$(mktemp -d /tmp/fftune-pg-XXXXXX)"
    if ! pg_cluster_start "$dir" >/dev/null; then pg_cluster_stop "$dir"; exit 1; fi
    echo "$dir" >"$PG_STATE"
  fi
  echo "export FFTUNE_TEST_POSTGRES='postgresql://fftune@/fftune_test?host=$(cat "$PG_STATE")'"
}

cmd_pg_stop() {
  if [ -f "$PG_STATE" ]; then
    pg_cluster_stop "$(cat "$PG_STATE")"
    rm -f "$PG_STATE"
    log "the test PostgreSQL is stopped and removed"
  else
    log "no test PostgreSQL is running"
  fi
}

cmd_build() {
  ensure_packages
  build build/release Release
}

cmd_test() {
  ensure_packages
  ensure_node_modules
  log "Release build and tests"
  # The benchmarks are not tests: ./fftune.sh bench builds and runs them.
  build build/release Release -DFFTUNE_BUILD_BENCH=OFF
  start_test_postgres
  ctest --test-dir build/release --output-on-failure -j "$JOBS"
  # The bounded fuzz run: a Clang build under AddressSanitizer + UBSan (build/fuzz) of the
  # fuzzers and the part of core they instrument, then each CI fuzzer for a minute on its seeds
  # and its past findings (fuzz/regressions/), two at a time, with a fixed seed. It replaced the
  # GCC sanitizer build of the core suite in CI: with both, CI took 27.5 min of the 30 on this
  # 2-core machine (2026-12-15). ./fftune.sh test-sanitizers runs every suite under the
  # sanitizers (core, storage, the daemon's) and is run before a change to the numerics or the
  # storage lands.
  log "Clang + AddressSanitizer + UndefinedBehaviorSanitizer: each fuzzer for a minute"
  fuzz_build
  env "${SANITIZER_ENV[@]}" ctest --test-dir build/fuzz --output-on-failure -j "$JOBS" -L '^fuzz$'
  log "all tests passed"
}

VAR="$ROOT/var"
PID_FILE="$VAR/fftuned.pid"
PORT_FILE="$VAR/fftuned.port"

daemon_alive() {
  [ -f "$PID_FILE" ] && kill -0 "$(cat "$PID_FILE")" 2>/dev/null && [ -f "$PORT_FILE" ] &&
    curl -fsS "http://127.0.0.1:$(cat "$PORT_FILE")/api/v1/health" >/dev/null 2>&1
}

# start_daemon: starts build/release/server/fftuned on 127.0.0.1, port 8080 or the next free one.
start_daemon() {
  mkdir -p "$VAR"
  local port
  for port in $(seq 8080 8099); do
    rm -f "$PORT_FILE"
    nohup "$ROOT/build/release/server/fftuned" serve --listen 127.0.0.1 --port "$port" \
      --storage "sqlite:$VAR/fftune.db" --port-file "$PORT_FILE" >>"$VAR/fftuned.log" 2>&1 &
    echo $! >"$PID_FILE"
    for _ in $(seq 1 100); do
      if daemon_alive; then return 0; fi
      kill -0 "$(cat "$PID_FILE")" 2>/dev/null || break
      sleep 0.05
    done
    kill "$(cat "$PID_FILE")" 2>/dev/null || true
  done
  log "could not start fftuned on ports 8080-8099; see $VAR/fftuned.log"
  exit 1
}

cmd_stop() {
  if [ -f "$PID_FILE" ] && kill -0 "$(cat "$PID_FILE")" 2>/dev/null; then
    local pid; pid="$(cat "$PID_FILE")"
    kill -TERM "$pid"
    for _ in $(seq 1 100); do kill -0 "$pid" 2>/dev/null || break; sleep 0.1; done
    log "fftuned (pid $pid) stopped"
  else
    log "fftuned is not running"
  fi
  rm -f "$PID_FILE" "$PORT_FILE"
}

# sanitizer_tests TARGET… [ctest args…]: Debug + ASan/UBSan build of the targets, then ctest.
sanitizer_tests() {
  local targets=() args=()
  for a in "$@"; do case "$a" in -*) args+=("$a") ;; *) if [ ${#args[@]} -gt 0 ]; then args+=("$a"); else targets+=("$a"); fi ;; esac; done
  # -g1 (line tables only): sanitizer reports keep file:line; full debug info of the Eigen-heavy
  # code would double the compile time of this stage.
  cmake -S "$ROOT" -B build/asan -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DFFTUNE_SANITIZE=ON \
    -DFFTUNE_BUILD_BENCH=OFF >/dev/null
  if [ ${#targets[@]} -gt 0 ]; then cmake --build build/asan -j "$JOBS" --target "${targets[@]}"; else cmake --build build/asan -j "$JOBS"; fi
  ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1 \
    ctest --test-dir build/asan --output-on-failure -j "$JOBS" "${args[@]}"
}

SANITIZER_ENV=(ASAN_OPTIONS=detect_leaks=1:abort_on_error=1 UBSAN_OPTIONS=print_stacktrace=1:halt_on_error=1)

# fuzz_build [TARGET…]: the libFuzzer targets of fuzz/ (FFTUNE_FUZZ: Clang, ASan/UBSan, Debug -g1)
# in build/fuzz, and only they (target fuzzers) with the part of core they instrument, plus
# TARGETs of the same build (core_tests builds there too). There, `ctest --test-dir build/fuzz
# -L fuzz -j 2` is the bounded run: each CI fuzzer for a minute.
fuzz_build() {
  cmake -S "$ROOT" -B build/fuzz -G Ninja -DCMAKE_BUILD_TYPE=Debug -DCMAKE_CXX_FLAGS_DEBUG=-g1 -DCMAKE_CXX_COMPILER=clang++ \
    -DFFTUNE_FUZZ=ON -DFFTUNE_BUILD_BENCH=OFF >/dev/null
  cmake --build build/fuzz -j "$JOBS" --target fuzzers "$@"
}

# ./fftune.sh fuzz [SECONDS]: every fuzzer of fuzz/ for SECONDS (default 600) each, two at a time;
# the corpora grow in build/fuzz/fuzz/<target>/corpus, findings land in …/artifacts/ and fail
# the command. Then fuzz_mat_v73: HDF5's faults on damaged v7.3 files are known and isolated by
# the daemon's child process, so it runs in fork mode past them and collects each input (each
# owes a test that the daemon answers 400: MatApi.FilesTheFuzzersFoundAreRefusedWithA400).
cmd_fuzz() {
  local seconds="${1:-600}" out="$ROOT/build/fuzz/fuzz"
  ensure_packages
  fuzz_build
  local failed=()
  run_pair() {
    local pids=() names=() i
    for name in "$@"; do
      env "${SANITIZER_ENV[@]}" "$ROOT/fuzz/run_fuzzer.sh" "$out/fuzz_$name" "$ROOT/fuzz/corpus/$name" "$out/$name" "$seconds" &
      pids+=($!); names+=("$name")
    done
    for i in "${!pids[@]}"; do wait "${pids[$i]}" || failed+=("${names[$i]}"); done
  }
  log "fuzzing: $seconds s per target, two at a time"
  run_pair model_json trial_csv
  run_pair router mat
  env "${SANITIZER_ENV[@]}" "$ROOT/fuzz/run_fuzzer.sh" "$out/fuzz_mat_v73" "$ROOT/fuzz/corpus/mat" "$out/mat_v73" "$seconds" \
    -fork=2 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 -detect_leaks=0 || true
  log "fuzz_mat_v73 (HDF5, isolated by the child process): $(ls "$out/mat_v73/artifacts" | wc -l) inputs in $out/mat_v73/artifacts/"
  if [ ${#failed[@]} -gt 0 ]; then log "findings in: ${failed[*]} ($out/<target>/artifacts/)"; exit 1; fi
  log "no findings"
}

cmd_test_sanitizers() {
  ensure_packages
  ensure_node_modules
  sanitizer_tests
}

cmd_demo() {
  ensure_packages
  build build/release Release
  if daemon_alive; then
    # Restart so that the demo always runs the binary just built.
    cmd_stop
  fi
  start_daemon
  local base; base="http://127.0.0.1:$(cat "$PORT_FILE")"
  local api="$base/api/v1"
  log "fftuned running at $base (pid $(cat "$PID_FILE"), log $VAR/fftuned.log)"
  post() { curl -fsS -X POST -H 'Content-Type: application/json' -d "$2" "$api$1"; }
  local axis ref trial
  # A second demo reuses the axis and reference of the first (the history accumulates trials).
  axis=$(curl -fsS "$api/axes?name=demo-dai-double-mass&limit=1" | jq -r '.items[0].id // empty')
  [ -n "$axis" ] || axis=$(post /axes '{"name":"demo-dai-double-mass","preset":"dai-double-mass"}' | jq -r .id)
  ref=$(curl -fsS "$api/references?kind=fourth_order&limit=100" | jq -r '[.items[] | select(.name=="seed 000 trajectory one, 10 ms at rest first")][0].id // empty')
  # The move starts after 10 ms at rest, as on a machine: the learned, non-causal feedforward
  # starts before the move (ΔF previews d samples).
  [ -n "$ref" ] || ref=$(post /references '{"name":"seed 000 trajectory one, 10 ms at rest first","sample_time":0.0002,"kind":"fourth_order",
        "distance":0.06,"velocity":0.6,"acceleration":30,"jerk":2000,"snap":6e6,"lead_in":0.01,"dwell":0.05}' | jq -r .id)
  trial=$(post "/axes/$axis/simulate" "{\"reference_id\":$ref}")
  echo
  echo "axis $axis (dai-double-mass): $(curl -fsS "$api/axes/$axis" | jq -r '.loop.channels[0] | "crossover \(.crossover_hz*100|round/100) Hz, phase margin \(.phase_margin_deg*10|round/10) deg"')"
  echo "reference $ref: seed 000 trajectory one (60 mm, 600 mm/s, 30 m/s^2, 2000 m/s^3, 6e6 m/s^4, after 10 ms at rest)"
  echo "trial $(echo "$trial" | jq -r .id), no feedforward: rms error $(echo "$trial" | jq -r '.metrics.rms*1e6*1000|round/1000') um, max |e| $(echo "$trial" | jq -r '.metrics.max*1e6*1000|round/1000') um"
  # Seed 000's whole procedure as one job: learn ILC on trajectory one, fit acc/jerk/snap, learn
  # the residual with it applied, search ΔF over d 0..15, m 0..20, n 0..20, and evaluate every
  # stage on trajectory one and on trajectory two (Table II).
  local ref2 job
  ref2=$(curl -fsS "$api/references?kind=fourth_order&limit=100" | jq -r '[.items[] | select(.name=="seed 000 trajectory two, 10 ms at rest first")][0].id // empty')
  [ -n "$ref2" ] || ref2=$(post /references '{"name":"seed 000 trajectory two, 10 ms at rest first","sample_time":0.0002,"kind":"fourth_order",
        "distance":0.06,"velocity":0.7,"acceleration":25,"jerk":2500,"snap":6e6,"lead_in":0.01,"dwell":0.05}' | jq -r .id)
  job=$(post /jobs "{\"kind\":\"pipeline\",\"params\":{\"axis_id\":$axis,\"reference_id\":$ref,\"evaluate_reference_ids\":[$ref2]}}" | jq -r .id)
  local result; result=$(curl -fsS "$api/jobs/$job?wait=60")
  if [ "$(echo "$result" | jq -r .status)" != "succeeded" ]; then
    echo "pipeline job $job: $(echo "$result" | jq -r '.status + ": " + (.error // "")')" >&2
    return 1
  fi
  echo
  echo "pipeline job $job (seed 000: ILC -> acc/jerk/snap fit -> residual ILC -> dF search -> evaluation):"
  echo "$result" | jq -r --argjson r1 "$ref" '.result.stages[] | [(if .reference_id == $r1 then "trajectory one" else "trajectory two" end), .name,
      .rms, .max] | @tsv' |
    awk -F'\t' 'function len(x) { return x >= 1e-6 ? sprintf("%.3g um", x * 1e6) : sprintf("%.3g nm", x * 1e9) }
      BEGIN { printf "  %-15s %-15s %12s %12s\n", "reference", "stage", "rms error", "max |e|" }
      { printf "  %-15s %-15s %12s %12s\n", $1, $2, len($3), len($4) }'
  echo "$result" | jq -r '.result.coefficients | "  fitted: acceleration \(.acceleration) kg, jerk \(.jerk) kg s, snap \(.snap) kg s^2 (paper: 25, 0.01, 2.16e-6)"'
  echo "$result" | jq -r '.result.deltaf | "  dF: d = \(.best.d), m = \(.best.m), n = \(.best.n) of \(.candidates_evaluated) candidates (\(.stable_count) stable), output error \(.best.fit_error) N rms"'
  echo
  echo "report:  $base/reports/jobs/$job"
  echo "         $base/reports/controllers/$(echo "$result" | jq -r '.result.controller_ids["basis+deltaf"]')"
  echo "         $base/reports/axes/$axis"
  echo "         $base/reports"
  echo "fftuned keeps running; ./fftune.sh stop stops it."
}

cmd_bench() {
  # The peers in bench/peers/: numpy/scipy, and GNU Octave with its control and signal packages.
  PACKAGES+=(python3-numpy python3-scipy octave octave-control octave-signal)
  ensure_packages
  build build/release Release -DFFTUNE_BUILD_BENCH=ON
  # Every driver appends its figures to one rows file (bench/summary_row.h, .py); their own
  # tables and the Google Benchmark output go to the log; bench/summary.py prints the one table.
  local out="$ROOT/build/release/bench" bin="$ROOT/build/release"
  export FFTUNE_BENCH_ROWS="$out/rows.jsonl"
  local log="$out/bench.log"
  : >"$FFTUNE_BENCH_ROWS"
  : >"$log"
  run_bench() {
    echo "bench: $*" | tee -a "$log" >&2
    if ! "$@" >>"$log" 2>&1; then
      echo "bench: $1 failed; the end of $log:" >&2
      tail -30 "$log" >&2
      return 1
    fi
  }
  # The kernels first, on a machine with nothing else running (no daemon, no PostgreSQL yet).
  run_bench "$bin/bench/deltaf_peer"
  run_bench "$bin/bench/kernels_peer"
  # Time and peak memory against N for every kernel; the plots go to docs/img/.
  run_bench "$bin/bench/scaling"
  run_bench "$bin/bench/noilc_memory"
  run_bench "$bin/bench/noilc_bench" --benchmark_min_time=0.2
  run_bench "$bin/bench/deltaf_bench" --benchmark_min_time=0.2
  run_bench "$bin/bench/mdi_bench" --benchmark_min_time=0.2
  run_bench "$bin/bench/kernels_bench" --benchmark_min_time=0.2
  run_bench "$bin/bench/plant_family_bench" --loops 1000
  run_bench /usr/bin/python3 "$ROOT/bench/api_driver.py" "$bin/server/fftuned"
  # Every job kind's memory estimate against its measured peak (docs/reliability.md "Job budgets").
  run_bench /usr/bin/python3 "$ROOT/bench/job_memory.py" "$bin/server/fftuned"
  # Load: 8 clients for 60 s, job workers saturated in the second half (docs/reliability.md "Load").
  run_bench /usr/bin/python3 "$ROOT/bench/loadtest.py" "$bin/server/fftuned" --seconds 60 --clients 8
  # Scale-out over PostgreSQL: a throwaway cluster, stopped by the trap.
  start_test_postgres
  run_bench /usr/bin/python3 "$ROOT/bench/scaleout.py" "$bin/server/fftuned" "$FFTUNE_TEST_POSTGRES"
  local machine
  machine="$(nproc) cores, $(grep -m1 'model name' /proc/cpuinfo | sed 's/.*: //'), load $(cut -d' ' -f1 /proc/loadavg), $(date -u '+%Y-%m-%d %H:%M UTC')"
  /usr/bin/python3 "$ROOT/bench/summary.py" "$FFTUNE_BENCH_ROWS" --machine "$machine" | tee "$out/summary.md"
  echo "(each driver's own tables: $log; this table: $out/summary.md)"
}

usage() {
  cat <<USAGE
usage: ./fftune.sh COMMAND
  demo    install what is missing, build, start fftuned on 127.0.0.1 and run the demo through its API
  stop    stop the fftuned started by demo
  test    install what is missing, build and run every test suite (Release), then the CI
          fuzzers (Clang, ASan/UBSan) for 60 s each
  test-sanitizers   every suite under ASan/UBSan (slow)
  fuzz [SECONDS]    build the libFuzzer targets of fuzz/ (Clang) and run each for SECONDS (default 600)
  build   install what is missing and build Release into build/release
  bench   build Release, run the benchmarks and print one table of every figure (docs/performance.md)
  pg-start  start a throwaway PostgreSQL for the storage tests (prints the export of FFTUNE_TEST_POSTGRES)
  pg-stop   stop and remove it
USAGE
}

case "${1:-}" in
  demo) cmd_demo ;;
  stop) cmd_stop ;;
  test) cmd_test ;;
  test-sanitizers) cmd_test_sanitizers ;;
  fuzz) cmd_fuzz "${2:-600}" ;;
  build) cmd_build ;;
  bench) cmd_bench ;;
  pg-start) cmd_pg_start ;;
  pg-stop) cmd_pg_stop ;;
  -h|--help|help|"") usage ;;
  *) usage; exit 2 ;;
esac
