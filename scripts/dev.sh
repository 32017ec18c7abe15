#!/usr/bin/env bash
# The edit-and-test loop: rebuilds what depends on the given files (default: the files
# git reports changed) and reruns the tests of exactly the programs that include them.
#   bash scripts/dev.sh include/tfc/formation/formation.hpp
# Needs a build folder made by scripts/test.sh (BUILD_DIR, default build): the header
# dependencies come from its ninja log of the last build. Benchmarks are rebuilt and
# smoke-run only with TFC_DEV_BENCH=1 (CI always runs them).
set -euo pipefail
cd "$(dirname "$0")/.."
build=${BUILD_DIR:-build}
export CCACHE_BASEDIR="$PWD"
[ -f "$build/build.ninja" ] || { echo "dev.sh: no build in $build; run scripts/test.sh first" >&2; exit 1; }
files=("$@")
if [ ${#files[@]} -eq 0 ]; then
  mapfile -t files < <(git status --porcelain -- include src tests apps benchmarks | awk '{print $NF}')
fi
[ ${#files[@]} -gt 0 ] || { echo "dev.sh: nothing changed"; exit 0; }
# The targets with a unit that includes (or is) one of the files.
mapfile -t targets < <(ninja -C "$build" -t deps | awk -v files="${files[*]}" '
  BEGIN { n = split(files, f, " ") }
  /^[^ ]/ { object = $1; sub(/:$/, "", object); next }
  { for (i = 1; i <= n; ++i) if (index($1, f[i]) && match(object, /CMakeFiles\/[^\/]+\.dir\//)) {
      t = substr(object, RSTART + 11, RLENGTH - 16); print t } }' | sort -u)
[ ${#targets[@]} -gt 0 ] || { echo "dev.sh: no unit includes ${files[*]}"; exit 0; }
regex=()
build_targets=()
for t in "${targets[@]}"; do
  case $t in
    tfc_riccati | tfc_paths | tfc_catch_main)  # linked by every program
      build_targets+=(test_core test_sim test_systems formation_sim lqr_designs)
      regex+=("^test_" "^formation_sim_" "^answer_") ;;
    test_*) build_targets+=("$t"); regex+=("^$t:") ;;
    formation_sim) build_targets+=("$t"); regex+=("^formation_sim_" "^answer_") ;;
    bench_*) [ "${TFC_DEV_BENCH:-}" = 1 ] && { build_targets+=("$t"); regex+=("^${t}_smoke\$"); } ;;
    *) build_targets+=("$t") ;;
  esac
done
[ ${#build_targets[@]} -gt 0 ] || { echo "dev.sh: only benchmarks include ${files[*]} (TFC_DEV_BENCH=1 builds them)"; exit 0; }
mapfile -t build_targets < <(printf '%s\n' "${build_targets[@]}" | sort -u)
echo "dev.sh: ${files[*]} -> ${build_targets[*]}"
cmake --build "$build" --parallel 2 --target "${build_targets[@]}"
[ ${#regex[@]} -gt 0 ] || exit 0
pattern=$(IFS='|'; echo "${regex[*]}")
ctest --test-dir "$build" --output-on-failure --parallel 2 -R "$pattern" -LE '^benchmark$|packaging'
