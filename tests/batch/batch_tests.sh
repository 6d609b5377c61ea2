#!/usr/bin/env bash
# `sensorflow batch`: a dozen generated recordings, two of them broken; a sweep; a batch killed
# with SIGKILL half way and resumed must give byte-identical outputs and redo only what is missing.
set -uo pipefail
sf=$(realpath "$1")
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
failures=0
fail() { echo "FAIL: $*"; failures=$((failures + 1)); }

mkdir in
for i in $(seq 1 10); do
  awk -v n=$((2000 + 100 * i)) -v k="$i" 'BEGIN { print "t,x"; for (j = 0; j < n; j++) printf "%d,%.6f\n", j, sin(j * 0.01 * k) }' >"in/rec$(printf %02d "$i").csv"
done
printf 't,x\n0,1\n1,2x\n2,3\n' >in/bad_number.csv
printf 't,x\n0,1\n1,2\n2' >in/truncated.csv
cat >graph.toml <<'TOML'
[graph]
connections = ["src.x -> k.in", "k.out -> st.in", "k.out -> f.x"]
[blocks.src]
type = "csv_source"
path = "in/rec01.csv"
columns = ["x"]
sample_rate_hz = 100.0
[blocks.k]
type = "gain"
k = 1.0
[blocks.st]
type = "stats"
[blocks.f]
type = "csv_sink"
path = "scaled.csv"
columns = ["x"]
TOML

# 1. Failure isolation: ten complete, two reported, exit code 1.
"$sf" batch graph.toml --inputs 'in/*.csv' -j 2 --out out1 -q >log1 2>&1
rc=$?
[[ $rc -eq 1 ]] || fail "batch with broken inputs exited $rc, not 1"
ok=$(grep -c ',ok,' out1/summary.csv)
[[ $ok -eq 10 ]] || fail "expected 10 complete runs, summary has $ok"
grep -q 'bad_number.csv.*,failed,.*bad_number.csv:3: column 2 (x): not a number' out1/summary.csv || fail "bad number not reported"
grep -q 'truncated.csv.*,failed,.*truncated.csv:4: column 2 (x): the row has only 1 fields' out1/summary.csv || fail "truncated file not reported"
[[ $(ls out1/rec*/scaled.csv | wc -l) -eq 10 ]] || fail "outputs missing"
grep -q '"status": "failed"' out1/summary.json || fail "summary.json lacks the failures"

# 2. A sweep: one row per grid point with its parameters, figures that follow them.
"$sf" batch graph.toml --inputs 'in/rec0[12].csv' --sweep k.k=1,2,-3 --sweep f.time=true,false -q --out out2 >/dev/null 2>&1 || fail "sweep failed"
rows=$(($(wc -l <out2/summary.csv) - 1))
[[ $rows -eq 12 ]] || fail "sweep summary has $rows rows, not 2 x 3 x 2 = 12"
head -1 out2/summary.csv | grep -q '^input,k.k,f.time,status' || fail "sweep columns missing: $(head -1 out2/summary.csv)"
# Figures by column name (columns are sorted by name so that --resume cannot move them).
column_of() { head -1 "$2" | tr ',' '\n' | grep -nx "$1" | cut -d: -f1; }
max_col=$(column_of st.max out2/summary.csv)
max1=$(awk -F, -v c="$max_col" '$1 ~ /rec01/ && $2 == "1" && $3 == "true" { print $c }' out2/summary.csv)
max2=$(awk -F, -v c="$max_col" '$1 ~ /rec01/ && $2 == "2" && $3 == "true" { print $c }' out2/summary.csv)
awk -v a="$max1" -v b="$max2" 'BEGIN { exit !(b > 1.99 * a && b < 2.01 * a) }' || fail "k=2 max ($max2) is not twice k=1 max ($max1)"
[[ -f out2/rec01/k.k=-3_f.time=false/scaled.csv ]] || fail "grid folder missing"

# 2b. Sweeps reach inside a model: an element of a component, and whole inline tables; a sweep
# that names nothing is refused before any run starts (exit 2, no run folder), with the nearest key.
cat >kf.toml <<'TOML'
[graph]
connections = ["src -> kf", "kf.signal -> st"]
[blocks.src]
type = "white_noise"
std_dev = 1.0
sample_rate_hz = 10.0
samples = 2000
seed = 1
[blocks.kf]
type = "kalman"
outputs = ["signal"]
model = { signal = [ { type = "random_walk", name = "rate", variance_per_step = 1e-6 } ], noise = [ { type = "white", variance = 1.0 } ] }
[blocks.st]
type = "stats"
TOML
"$sf" batch kf.toml --sweep 'kf.model.signal[0].variance_per_step=1e-6,1e-2' --out out_kf -q >/dev/null 2>&1 || fail "sweep of a model parameter failed"
std_col=$(column_of st.std out_kf/summary.csv)
std_small=$(awk -F, -v c="$std_col" '$2 == "1e-6" { print $c }' out_kf/summary.csv)
std_large=$(awk -F, -v c="$std_col" '$2 == "1e-2" { print $c }' out_kf/summary.csv)
awk -v a="$std_small" -v b="$std_large" 'BEGIN { exit !(b > 3 * a) }' || fail "a larger signal variance did not pass more noise ($std_small, $std_large)"
"$sf" batch kf.toml --sweep 'kf.model={ signal = [ { type = "random_walk", variance_per_step = 1e-3 } ], noise = [ { type = "white", variance = 1.0 } ] },{ signal = [ { type = "random_walk", variance_per_step = 1e-5 } ], noise = [ { type = "white", variance = 1.0 } ] }' --out out_tables -q >/dev/null 2>&1 || fail "sweep of inline tables failed"
[[ $(grep -c ',ok,' out_tables/summary.csv) -eq 2 ]] || fail "a sweep of two inline tables did not give two runs"
"$sf" batch kf.toml --sweep 'kf.model.signal[0].variance_per_sep=1e-6,1e-4' --out out_bad -q >bad.log 2>&1
rc=$?
[[ $rc -eq 2 ]] || fail "a misspelt sweep exited $rc, not 2"
[[ ! -e out_bad ]] || fail "a misspelt sweep started runs"
grep -q "did you mean 'variance_per_step'" bad.log || fail "the misspelt sweep's message: $(cat bad.log)"

# 3. kill -9 half way, then --resume: byte-identical, only the missing runs redone.
for i in $(seq 1 12); do
  awk -v n=400000 -v k="$i" 'BEGIN { print "t,x"; for (j = 0; j < n; j++) printf "%d,%.6f\n", j, sin(j * 0.001 * k) }' >"in/big$(printf %02d "$i").csv"
done
rm in/rec*.csv in/bad_number.csv in/truncated.csv
"$sf" batch graph.toml --inputs 'in/big*.csv' -j 2 --out reference -q >/dev/null 2>&1 || fail "uninterrupted batch failed"
"$sf" batch graph.toml --inputs 'in/big*.csv' -j 1 --out killed -q >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 200); do
  [[ $(ls killed/*/.sensorflow-run.toml 2>/dev/null | wc -l) -ge 4 ]] && break
  sleep 0.05
done
kill -9 $pid 2>/dev/null
wait $pid 2>/dev/null
done_before=$(ls killed/*/.sensorflow-run.toml 2>/dev/null | wc -l)
[[ $done_before -ge 1 && $done_before -lt 12 ]] || fail "the kill did not land half way ($done_before of 12 complete)"
# A killed run leaves temporaries, never a half-written output: whatever carries an output's name is
# whole. The kill may land between an output's rename and its run's marker; that run is simply redone.
for d in killed/*/; do
  name=$(basename "$d")
  [[ -f $d/scaled.csv ]] && ! cmp -s "$d/scaled.csv" "reference/$name/scaled.csv" && fail "$d/scaled.csv is half-written"
  [[ -f $d/.sensorflow-run.toml && ! -f $d/scaled.csv ]] && fail "$d has a completion marker but no output"
done
"$sf" batch graph.toml --inputs 'in/big*.csv' -j 2 --out killed --resume -q >/dev/null 2>&1 || fail "resume failed"
resumed=$(grep -c ',ok,true,' killed/summary.csv)
# The columns do not move with --resume, and a resumed run's outcome is its own.
[[ $(head -1 killed/summary.csv) == $(head -1 reference/summary.csv) ]] ||
  fail "summary columns moved with --resume: $(head -1 killed/summary.csv)"
[[ $resumed -eq $done_before ]] || fail "resume skipped $resumed runs, $done_before were complete"
for d in reference/*/; do
  name=$(basename "$d")
  cmp -s "$d/scaled.csv" "killed/$name/scaled.csv" || fail "$name differs after resume"
done
leftovers=$(find killed -name '*.partial-*' | wc -l)
# Temporaries of the killed run may remain beside finished outputs; they never carry an output's name.
[[ $(find killed -name 'scaled.csv' | wc -l) -eq 12 ]] || fail "not every output exists after resume"
echo "(temporaries left by the killed process: $leftovers)"

# 4. A changed input is redone by --resume.
echo "400000,0.5" >>in/big01.csv
"$sf" batch graph.toml --inputs 'in/big*.csv' -j 2 --out killed --resume -q >/dev/null 2>&1 || fail "second resume failed"
[[ $(grep -c ',ok,true,' killed/summary.csv) -eq 11 ]] || fail "a changed input was not redone"

# 5. Usage errors exit 2, as README says.
"$sf" batch graph.toml --inputs 'nothing/*.csv' -q >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "empty glob not a usage error"
"$sf" batch graph.toml --inputs 'in/*.csv' --sweep k.k -q >/dev/null 2>&1; [[ $? -eq 2 ]] || fail "bad sweep not a usage error"

# 5b. Without --bind, the one input-file parameter the graph sets is bound; an optional one left
# unset (here the temperature correction's calibration file) is no candidate.
cat >bind.toml <<'TOML'
[graph]
connections = ["src.x -> tc.in", "src.x -> tc.temperature", "tc -> st"]
[blocks.src]
type = "csv_source"
path = "in/big01.csv"
columns = ["x"]
units = ["degC"]
sample_rate_hz = 100.0
[blocks.tc]
type = "temperature_correction"
t_ref_degc = 0.0
offset = [0.0]
[blocks.st]
type = "stats"
TOML
"$sf" batch bind.toml --inputs "in/big0[12].csv" --out bound -q >bind.log 2>&1 || fail "batch without --bind did not bind src.path: $(cat bind.log)"

# 6. SIGINT stops a batch with exit code 130, within a second.
"$sf" batch graph.toml --inputs 'in/big*.csv' -j 1 --out interrupted -q >/dev/null 2>&1 &
pid=$!
for _ in $(seq 1 100); do
  [[ $(ls interrupted/*/.sensorflow-run.toml 2>/dev/null | wc -l) -ge 1 ]] && break
  sleep 0.05
done
kill -INT $pid
start=$(date +%s%N)
wait $pid
rc=$?
elapsed_ms=$(( ($(date +%s%N) - start) / 1000000 ))
[[ $rc -eq 130 ]] || fail "interrupted batch exited $rc, not 130"
[[ $elapsed_ms -lt 1000 ]] || fail "the batch took $elapsed_ms ms to stop"

if [[ $failures -eq 0 ]]; then echo "batch: 6 passed, 0 failed"; else echo "batch: $failures failed"; fi
[[ $failures -eq 0 ]]
