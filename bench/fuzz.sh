#!/usr/bin/env bash
# Fuzzes the readers of outside bytes with libFuzzer (tests/fuzz/): builds them with Clang,
# instrumented for coverage, AddressSanitizer and UndefinedBehaviorSanitizer, in build/fuzz, then
# runs each target for the time given, one after another (or --jobs at once).
#
#   bench/fuzz.sh                          # every target, 600 s each
#   bench/fuzz.sh --seconds 60 bvh         # one target, a minute
#
# Each target starts from its committed corpus (tests/fuzz/corpus/<target>/, which the tests
# replay) and, for the Human3.6M readers, the first lines of the real files in $H36M_DIR. What it
# learns is kept in out/fuzz/corpus/<target>/ (a next run goes on from there). A finding is
# written to out/fuzz/findings/<target>/ and stops that target, and the script then exits 1. To
# keep a finding as a regression, fix it and copy the file into tests/fuzz/corpus/<target>/ as
# crash_<what>. out/fuzz/summary.txt gets a line per target run: its executions, coverage (edges)
# and findings.
set -euo pipefail
cd "$(dirname "$0")/.."

seconds=600
jobs=1
targets=()
all=(h36m_text h36m_gzip bvh safetensors checkpoint train_log view_layout)
while (($#)); do
  case $1 in
    --seconds) seconds=$2; shift 2 ;;
    --jobs) jobs=$2; shift 2 ;;
    -h|--help) sed -n "2,16p" "$0"; exit 0 ;;
    -*) echo "fuzz.sh: unknown option $1" >&2; exit 2 ;;
    *) [[ " ${all[*]} " == *" $1 "* ]] || { echo "fuzz.sh: no target '$1' (targets: ${all[*]})" >&2; exit 2; }
       targets+=("$1"); shift ;;
  esac
done
((${#targets[@]})) || targets=("${all[@]}")
if [[ -z ${H36M_DIR:-} && -d ../shared/data/h36m ]]; then H36M_DIR=$PWD/../shared/data/h36m; fi

# Debian's clang links libFuzzer from libclang-rt-<version>-dev.
scripts/install-packages.sh clang
clang_major=$(clang++ --version | sed -n 's/.*clang version \([0-9]*\).*/\1/p' | head -n 1)
scripts/install-packages.sh "libclang-rt-$clang_major-dev"
# OpenMP is off: Clang's needs libomp, and a fuzz target multiplies no large matrices.
scripts/setup.sh build/fuzz -DCMAKE_CXX_COMPILER=clang++ -DMWAE_FUZZ=ON -DMWAE_OPENMP=OFF \
  -DCMAKE_BUILD_TYPE=Debug "-DCMAKE_CXX_FLAGS_DEBUG=-O1 -g"

out=out/fuzz
mkdir -p "$out"
seeds=$out/seeds
if [[ -n ${H36M_DIR:-} && -d $H36M_DIR ]]; then
  mkdir -p "$seeds/h36m_text" "$seeds/h36m_gzip"
  for f in $(find "$H36M_DIR" -name '*_1.txt' | sort | head -n 3); do
    head -n 4 "$f" > "$seeds/h36m_text/$(basename "$(dirname "$f")")_$(basename "$f")"
  done
  for f in $(find "$H36M_DIR" -name '*_1.txt.gz' | sort | head -n 3); do
    name=$(basename "$(dirname "$f")")_$(basename "$f")
    { gzip -dc "$f" || true; } | head -n 4 | gzip -n > "$seeds/h36m_gzip/$name"  # gzip: SIGPIPE at head's end
    head -c 2000 "$f" > "$seeds/h36m_gzip/cut_$name"  # a real stream, cut short
  done
fi

run() {  # run TARGET: fuzz it for $seconds into out/fuzz/, its log out/fuzz/TARGET.log
  local t=$1 dict=()
  case $t in
    safetensors|checkpoint|view_layout) dict=(-dict=tests/fuzz/json.dict) ;;
    bvh) dict=(-dict=tests/fuzz/bvh.dict) ;;
  esac
  mkdir -p "$out/corpus/$t" "$out/findings/$t"
  local extra=() began=$SECONDS stamp
  stamp=$(mktemp)  # the findings of this run are those newer than it
  [[ -d $seeds/$t ]] && extra=("$seeds/$t")
  # -rss_limit_mb: a reader that allocates gigabytes because a header says so is a finding.
  set +e
  "build/fuzz/tests/fuzz/${t}_fuzz" -max_total_time="$seconds" -timeout=10 -rss_limit_mb=2048 -print_final_stats=1 \
    -artifact_prefix="$out/findings/$t/" "${dict[@]}" "$out/corpus/$t" "tests/fuzz/corpus/$t" "${extra[@]}" \
    > "$out/$t.log" 2>&1
  local status=$?
  set -e
  local execs cov ft findings
  findings=$(find "$out/findings/$t" -type f -newer "$stamp" | wc -l)
  execs=$(sed -n 's/^stat::number_of_executed_units: *//p' "$out/$t.log" | tail -n 1)
  cov=$(grep -o 'cov: [0-9]*' "$out/$t.log" | tail -n 1 | cut -d' ' -f2)
  ft=$(grep -o 'ft: [0-9]*' "$out/$t.log" | tail -n 1 | cut -d' ' -f2)
  printf '%s %-12s %5s s  %10s executions  %6s edges  %6s features  %5s inputs  %s findings (exit %s)\n' \
    "$commit" "$t" "$((SECONDS - began))" "${execs:-?}" "${cov:-?}" "${ft:-?}" \
    "$(find "$out/corpus/$t" -type f | wc -l)" "$findings" "$status" |
    tee -a "$out/summary.txt"
  rm -f "$stamp"
  ((findings == 0))  # a finding fails the script (after the other targets ran)
}

commit=$(git rev-parse --short HEAD)$(git diff --quiet HEAD -- . || echo +changes)
export -f run
export out seconds seeds commit
printf '%s\n' "${targets[@]}" | xargs -P "$jobs" -I{} bash -c 'run {}' ||
  { echo "fuzz.sh: findings in out/fuzz/findings/ (see out/fuzz/summary.txt)" >&2; exit 1; }
