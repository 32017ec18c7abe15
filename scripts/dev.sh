#!/usr/bin/env bash
# The edit-and-test loop: rebuilds what depends on the given files (default: the files
# git reports changed) and reruns the tests of exactly the programs that include them.
#   bash scripts/dev.sh include/tfc/formation/formation.hpp
# Needs a build folder made by scripts/test.sh (BUILD_DIR, default build): the header
# dependencies come from its ninja log of the last build.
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
for t in "${targets[@]}"; do
  case $t in
    tfc_riccati | tfc_paths | tfc_catch_main) regex=(".") ;;  # linked by every program
    test_*) regex+=("^$t: ") ;;
    formation_sim) regex+=("^formation_sim_" "^answer_") ;;
    bench_*) regex+=("^${t}_smoke\$") ;;
    lqr_designs) ;;
  esac
done
echo "dev.sh: ${files[*]} -> ${targets[*]}"
cmake --build "$build" --parallel 2
[ ${#regex[@]} -gt 0 ] || exit 0
pattern=$(IFS='|'; echo "${regex[*]}")
ctest --test-dir "$build" --output-on-failure --parallel 2 -R "$pattern" -LE '^benchmark$|packaging'
