#!/usr/bin/env bash
# formation_sim as a user can break it: scenario text that tries to run commands, output
# folders that are not tfc's, interrupted and concurrent runs, a full disk, a missing
# gnuplot, oversized input. Each case checks the exit status, the message and what is left
# on disk. Usage: cli_faults.sh FORMATION_SIM SCENARIO_DIR WORK_DIR [CASE...]
set -uo pipefail
sim=$1 scenarios=$2 work=$3
shift 3
rm -rf "$work" && mkdir -p "$work" && cd "$work" || exit 1
failures=0
fail() { echo "FAIL [$case]: $*"; failures=$((failures + 1)); }
# expect STATUS REGEX COMMAND...: runs the command, checks its status and that its output matches
expect() {
  local status=$1 pattern=$2
  shift 2
  local out
  out=$("$@" 2>&1)
  local got=$?
  [ "$got" = "$status" ] || fail "exit status $got, expected $status: $* -> $out"
  [[ "$out" =~ $pattern ]] || fail "output does not match '$pattern': $out"
}
scenario() {  # scenario FILE NAME: a copy of the shipped FILE under the name NAME
  sed "s|^name = .*|name = \"$2\"|" "$scenarios/$1.toml" > "$3"
}
want() { [ $# -eq 0 ] || [[ " $* " == *" $case "* ]]; }
cases=("$@")
run_case() { case=$1; want "${cases[@]}"; }

if run_case injection; then
  scenario ch3_waypoint_lqr "a';system('touch PWNED');'" inject.toml
  expect 0 "wrote" "$sim" --scenario inject.toml --plot --set simulation.t_end_s=20
  [ -e PWNED ] && fail "the scenario's name ran a command"
  ls "out/a';system('touch PWNED');'/trajectory.png" >/dev/null 2>&1 || fail "no figure under the literal name"
  expect 0 "wrote" "$sim" --scenario inject.toml --plot --set simulation.t_end_s=20 --out "o';system('touch PWNED2');'"
  [ -e PWNED2 ] && fail "--out ran a command"
  scenario ch3_waypoint_lqr 'a\\n!touch PWNED3' newline.toml
  expect 2 "key 'name': holds a control character" "$sim" --scenario newline.toml --plot
  [ -e PWNED3 ] && fail "a newline in the name ran a command"
fi

if run_case user_folders; then
  mkdir -p d && echo keep > d/precious.txt
  expect 4 "'d' is not empty and not a tfc result" "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out d
  [ -f d/precious.txt ] || fail "the user's file is gone"
  echo '{}' > d/summary.json
  expect 4 "not a tfc result" "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out d
  [ -f d/precious.txt ] || fail "a failed run removed a folder holding a summary.json"
  echo keep > here.txt
  expect 4 "is the working folder or holds it" "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out .
  [ -f here.txt ] || fail "--out . removed the working folder's files"
  echo file > afile
  expect 4 "exists and is not a folder" "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out afile
  [ "$(cat afile)" = file ] || fail "a file was replaced"
  mkdir -p out/victim sub && echo keep > out/victim/precious.txt
  scenario ch3_heading_pd "../victim" escape.toml
  (cd sub && expect 2 "key 'name': '../victim' holds a path separator" "$sim" --scenario ../escape.toml)
  scenario ch3_heading_pd "" empty.toml
  expect 2 "key 'name': '' is not a name" "$sim" --scenario empty.toml
  [ -f out/victim/precious.txt ] || fail "a name replaced a folder outside out/"
fi

if run_case failed_run_keeps_result; then
  expect 0 "wrote" "$sim" --scenario "$scenarios/ch6_network_loss.toml" --out kept --set simulation.t_end_s=5
  expect 2 "key 'simulation.engine'" "$sim" --scenario "$scenarios/ch6_network_loss.toml" --out kept --set simulation.engine=exact
  [ -f kept/summary.json ] || fail "a refused run removed the previous result"
  [ -z "$(ls -A | grep partial)" ] || fail "a staging folder was left: $(ls -A)"
fi

if run_case interrupt; then
  set -m  # job control: a background job of a script would otherwise ignore SIGINT, as no terminal's does
  for signal in INT TERM; do
    rm -rf long && "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out long >/dev/null || fail "first run"
    "$sim" --scenario "$scenarios/ch4_formation_smc.toml" --out long --set simulation.engine=monolithic >/dev/null 2>&1 &
    pid=$!
    for _ in $(seq 100); do compgen -G ".long.partial-*/timeseries.csv" >/dev/null && break; sleep 0.05; done
    sleep 0.3
    kill -"$signal" $pid
    wait $pid
    status=$?
    [ $status -ge 128 ] || fail "SIG$signal: exit status $status"
    grep -q ch3_heading_pd long/summary.json || fail "SIG$signal: the previous result is gone"
    compgen -G ".long.partial-*" >/dev/null && fail "SIG$signal: the staging folder was left: $(ls -A)"
  done
  set +m
fi

if run_case concurrent; then
  for try in 1 2 3; do
    for r in 1 2 3 4; do "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out same >/dev/null 2>&1 & done
    wait
    [ -f same/summary.json ] || fail "try $try: four runs into one folder lost the result"
  done
  compgen -G ".same.*" >/dev/null && fail "folders piled up beside the result: $(ls -A)"
fi

if run_case no_gnuplot; then
  expect 0 "warning: --plot: gnuplot is not on PATH" env PATH=/nonexistent "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out nogp --plot
  [ -f nogp/timeseries.csv ] || fail "the run's data was not kept"
fi

if run_case full_disk; then
  # A file-size limit (SIGXFSZ ignored, as a full disk fails a write with an error).
  limited() { (ulimit -f "$1" && trap '' XFSZ && shift && exec "$@"); }
  expect 0 "wrote" "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out disk
  expect 4 "output failed: cannot write .*timeseries.csv" limited 8 "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out disk
  expect 4 "output failed: .*timeseries.h5" limited 8 "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out disk \
    --set output.format=hdf5
  expect 4 "output failed: .*heading.png" limited 24 "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --out disk --plot \
    --set simulation.output_interval_s=5
  grep -q ch3_heading_pd disk/summary.json || fail "the previous result is gone"
  compgen -G ".disk.partial-*" >/dev/null && fail "a staging folder was left: $(ls -A)"
fi

if run_case listing; then
  expect 1 "--scenario-dir: cannot list /nonexistent" "$sim" --list --scenario-dir /nonexistent
fi

if run_case bounds; then
  # Each refused at once, before it takes time or memory (the timeout is the check).
  bounded() { timeout 10 "$@"; }
  { echo 'name = "deep"'; printf '[%s]\n' "$(printf 'a.%.0s' $(seq 30000))a"; } > deep.toml
  expect 2 "deep.toml:2: a key of 30001 dotted parts, more than 16" bounded "$sim" --scenario deep.toml
  expect 0 "unreadable: .*a key of 30001 dotted parts" bounded "$sim" --list --scenario-dir . 2>/dev/null
  { echo 'name = "nested"'; printf 'x = %s%s\n' "$(printf '[%.0s' $(seq 50000))" "$(printf ']%.0s' $(seq 50000))"; } > nested.toml
  expect 2 "nested.toml:2: arrays and tables nested more than 16 deep" bounded "$sim" --scenario nested.toml
  expect 2 "a key of at most 16 parts and 256 characters" \
    bounded "$sim" --scenario "$scenarios/ch3_heading_pd.toml" --set "$(printf 'a.%.0s' $(seq 20000))a=1"
  { cat "$scenarios/ch3_heading_pd.toml"; printf '[sweep]\nkey = "controller.Kp"\nvalues = [%s1]\n' "$(printf '1,%.0s' $(seq 200000))"; } > sweep.toml
  expect 2 "an array of more than 100000 entries" bounded "$sim" --scenario sweep.toml
  { cat "$scenarios/ch3_heading_pd.toml"; printf '[sweep]\nkey = "controller.Kp"\nvalues = [%s1]\n' "$(printf '1,%.0s' $(seq 2000))"; } > sweep2.toml
  expect 2 "key 'sweep.values': 2001 values, more than a sweep's 1000" bounded "$sim" --scenario sweep2.toml
  expect 2 "key 'formation.vehicles': value 1000000 is out of range \[2, 100000\]" \
    bounded "$sim" --scenario "$scenarios/ch4_scaling.toml" --set formation.vehicles=1000000
fi

[ $failures -eq 0 ] && echo "cli_faults: all cases passed" || echo "cli_faults: $failures failures"
[ $failures -eq 0 ]
