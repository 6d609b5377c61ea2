#!/usr/bin/env bash
# The command under bad input, faults and signals. Every case asserts: an exit code below 128
# (130 for an interrupt), a message without raw control characters, every previous output
# unchanged and no temporary (.sensorflow-*) left behind.
set -uo pipefail
sf=$1
src=$2
work=$(mktemp -d)
mounted=""
cleanup() {
  [[ -n $mounted ]] && umount "$mounted" 2>/dev/null
  rm -rf "$work"
}
trap cleanup EXIT
failures=0
passes=0
fail() {
  echo "FAIL: $*"
  failures=$((failures + 1))
}
pass() { passes=$((passes + 1)); }

# expect CODE PATTERN -- command...: the exit code, the pattern in stdout+stderr, and no byte
# of the output is a control character other than newline.
expect() {
  local code=$1 pattern=$2
  shift 3
  local out got
  out=$("$@" 2>&1)
  got=$?
  if [[ $got -ne $code ]] || ! grep -qE -- "$pattern" <<<"$out"; then
    fail "$* -> exit $got (wanted $code, pattern: $pattern), output:"
    echo "$out" | head -10
  elif LC_ALL=C grep -q $'[\x01-\x09\x0b-\x1f\x7f]' <<<"$out"; then
    fail "$* printed raw control characters"
  else
    pass
  fi
}

no_temporaries() { # no_temporaries DIR WHAT
  local left
  left=$(find "$1" -name '.sensorflow-*' 2>/dev/null | head -3)
  if [[ -n $left ]]; then fail "$2: temporaries left: $left"; else pass; fi
}

same_files() { # same_files SNAPSHOT DIR WHAT
  if [[ "$(cd "$2" && find . -type f ! -name '.sensorflow-*' | sort | xargs md5sum)" != "$1" ]]; then
    fail "$3: an existing output changed"
  else
    pass
  fi
}
snapshot() { (cd "$1" && find . -type f ! -name '.sensorflow-*' | sort | xargs md5sum); }

demo=$src/graphs/demo/noisy_sine.toml
long=(--set signal.duration_s=200 --set noise.duration_s=200)

# ---- Full disk and file-size limits: the failed run leaves the previous outputs as they were.
out=$work/full
mkdir -p "$out"
"$sf" run "$demo" --out "$out" -q >/dev/null 2>&1 || fail "the demo does not run"
before=$(snapshot "$out")
expect 1 "cannot write '.*noisy_sine.csv': File too large" -- \
  bash -c 'ulimit -f 100; exec "$@"' _ "$sf" run "$demo" --out "$out" -q "${long[@]}"
same_files "$before" "$out" "file-size limit"
no_temporaries "$out" "file-size limit"
small=$work/small
mkdir -p "$small"
if mount -t tmpfs -o size=256k tmpfs "$small" 2>/dev/null; then
  mounted=$small
  "$sf" run "$demo" --out "$small" -q >/dev/null 2>&1 || fail "the demo does not run on tmpfs"
  before=$(snapshot "$small")
  expect 1 "No space left on device.*|no partial output was kept" -- "$sf" run "$demo" --out "$small" -q "${long[@]}"
  same_files "$before" "$small" "full disk"
  no_temporaries "$small" "full disk"
  umount "$small" && mounted=""
else
  echo "note: cannot mount a tmpfs here (not root?); the full-disk case ran as a file-size limit only"
fi

# ---- Output paths: kept inside --out, located errors for impossible names, before anything runs.
out=$work/paths
mkdir -p "$out"
expect 3 "error: file.path = '\.\./escape.csv' would be written outside the output folder" -- \
  "$sf" run "$demo" --out "$out" --set "file.path=../escape.csv"
printf '[blocks.file]\npath = "../../escape.csv"\n' >"$work/escape.toml"
expect 3 "escape.toml:2:8: error: file.path = '../../escape.csv' would be written outside" -- \
  "$sf" run "$demo" --out "$out" --include "$work/escape.toml"
expect 3 "would be written outside the output folder" -- "$sf" run "$demo" --out "$out" --set "file.path=$work/abs.csv"
[[ ! -e $work/escape.csv && ! -e $work/abs.csv ]] && pass || fail "a refused output path was written"
expect 0 "summary.rms" -- "$sf" run "$demo" --out "$out" --allow-outside-out --set "file.path=$work/abs.csv"
[[ -f $work/abs.csv ]] && pass || fail "--allow-outside-out did not write the absolute path"
expect 3 "file name is 256 bytes long; file systems allow at most 255" -- \
  "$sf" run "$demo" --out "$out" --set "file.path=$(printf 'n%.0s' {1..256})"
expect 0 "summary.rms" -- "$sf" run "$demo" --out "$out" --set "file.path=$(printf 'n%.0s' {1..255})"
printf '[blocks.file]\npath = "a\\u0000b.csv"\n' >"$work/nul.toml"
expect 3 "output file name contains a NUL character" -- "$sf" run "$demo" --out "$out" --include "$work/nul.toml"
expect 3 "TMPDIR '.*' is not an existing folder" -- env TMPDIR="$work/no/such" "$sf" run "$demo" --out "$out"
no_temporaries "$out" "paths"

# ---- Graph files that are not files: /dev/zero, a FIFO, a folder.
expect 3 "'/dev/zero' is longer than 16 MiB" -- timeout 10 "$sf" validate /dev/zero
expect 3 "'/dev/zero' is longer than 16 MiB" -- timeout 10 "$sf" validate "$demo" --include /dev/zero
expect 3 "is a folder, not a TOML file" -- "$sf" validate "$demo" --include "$work"

# ---- Signals: each stops within a second, exit 130, no output, no temporary.
mkfifo "$work/graph.fifo" "$work/data.fifo"
interrupt() { # interrupt SIGNAL DELAY OUTDIR WHAT -- command...: the command stops in time
  local sig=$1 delay=$2 dir=$3 what=$4
  shift 5
  "$@" >"$work/sig.out" 2>&1 &
  local pid=$!
  sleep "$delay"
  local t0
  t0=$(date +%s%N)
  kill -s "$sig" "$pid" 2>/dev/null
  local waited=0
  while kill -0 "$pid" 2>/dev/null && [[ $waited -lt 50 ]]; do
    sleep 0.05
    waited=$((waited + 1))
  done
  if kill -0 "$pid" 2>/dev/null; then
    kill -9 "$pid"
    fail "$what: still running 2.5 s after SIG$sig"
    return
  fi
  wait "$pid"
  local code=$? ms=$((($(date +%s%N) - t0) / 1000000))
  if [[ $code -ne 130 ]]; then
    fail "$what: exit $code after SIG$sig (wanted 130): $(head -3 "$work/sig.out")"
  elif [[ $ms -gt 1500 ]]; then
    fail "$what: took $ms ms to stop after SIG$sig"
  elif ! grep -q "interrupted" "$work/sig.out"; then
    fail "$what: no 'interrupted' message"
  else
    pass
  fi
  if [[ -n $dir ]]; then
    no_temporaries "$dir" "$what"
    if [[ -n "$(find "$dir" -type f 2>/dev/null)" ]]; then fail "$what: left output files"; else pass; fi
  fi
}
interrupt TERM 0.8 "" "validate on a FIFO without writer" -- "$sf" validate "$work/graph.fifo"
interrupt INT 0.8 "" "include of a FIFO without writer" -- "$sf" validate "$demo" --include "$work/graph.fifo"
cat >"$work/fifo_source.toml" <<TOML
[graph]
connections = ["src.x -> out.x"]
[blocks.src]
type = "csv_source"
path = "data.fifo"
columns = ["x"]
sample_rate_hz = 10.0
[blocks.out]
type = "csv_sink"
path = "x.csv"
columns = ["x"]
TOML
interrupt TERM 0.8 "$work/sig_fifo" "csv_source on a FIFO without writer" -- "$sf" run "$work/fifo_source.toml" --out "$work/sig_fifo"
interrupt INT 0.8 "$work/sig_run" "a long run" -- "$sf" run "$demo" --out "$work/sig_run" \
  --set signal.duration_s=1e6 --set noise.duration_s=1e6
cat >"$work/slow_fit.toml" <<TOML
[graph]
connections = ["x -> fit"]
[blocks.x]
type = "white_noise"
sample_rate_hz = 100.0
samples = 200000
seed = 1
[blocks.fit]
type = "arma_fit"
path = "model.toml"
target_block = "kf"
max_fit_samples = 200000
TOML
interrupt INT 2 "$work/sig_fit" "a sink's long final fit" -- "$sf" run "$work/slow_fit.toml" --out "$work/sig_fit"
interrupt INT 0.8 "" "response over many frequencies" -- "$sf" response "$src/graphs/prefilters/lowpass.toml" lp --points 3000000
interrupt INT 0.8 "" "inspect on a FIFO without writer" -- "$sf" inspect "$work/data.fifo"
# An interrupted batch keeps the runs it completed and says in its summary which it did not.
# The signal goes once the first run has started (its folder exists), however slow the machine.
"$sf" batch "$demo" --out "$work/sig_batch" -j 1 -q --sweep "signal.amplitude=1,2,3,4,5,6,7,8" \
  --set signal.duration_s=1e5 --set noise.duration_s=1e5 >"$work/batch.out" 2>&1 &
pid=$!
for _ in $(seq 200); do
  [[ -d $work/sig_batch/signal.amplitude=1 ]] && break
  sleep 0.05
done
sleep 0.2
kill -INT "$pid"
wait "$pid"
code=$?
[[ $code -eq 130 ]] && pass || fail "batch: exit $code after SIGINT (wanted 130): $(head -3 "$work/batch.out")"
no_temporaries "$work/sig_batch" "batch"
grep -q ",interrupted," "$work/sig_batch/summary.csv" && pass || fail "batch summary does not mark interrupted runs"

# kill -9 leaves no temporary: outputs are unnamed (O_TMPFILE) until they are renamed into
# place. Where the file system cannot make unnamed files, the named ones left are removed, with a
# note, by the next run that writes to the folder.
"$sf" run "$demo" --out "$work/killed" -q --set signal.duration_s=1e6 --set noise.duration_s=1e6 &
pid=$!
sleep 1
kill -9 "$pid"
wait "$pid" 2>/dev/null
if [[ -n "$(find "$work/killed" -name '.sensorflow-*' 2>/dev/null)" ]]; then
  echo "note: this file system has no O_TMPFILE; checking that the next run cleans up"
  expect 0 "removed [0-9]+ temporary file\(s\) that an interrupted run left" -- \
    "$sf" run "$demo" --out "$work/killed" -q --set signal.duration_s=1 --set noise.duration_s=1
  rm -f "$work/killed"/noisy_sine*
fi
no_temporaries "$work/killed" "kill -9"
[[ -z "$(find "$work/killed" -type f 2>/dev/null)" ]] && pass || fail "kill -9 left an output"

# ---- Malformed graphs: located errors (file:line:column), exit 3, never a crash.
bad=$work/bad
mkdir -p "$bad"
printf '[graph\nconnections = []\n' >"$bad/unclosed.toml"
printf '[graph]\nconnections = ["a -> "]\n[blocks.a]\ntype="sine"\n' >"$bad/arrow.toml"
printf '[graph]\nconnections = ["a -> b"]\n[blocks.a]\ntype="sine"\n[blocks.b]\ntype="stats"\n[blocks.b]\ntype="null"\n' >"$bad/twice.toml"
printf '[graph]\nconnections = ["a -> b", "b -> a"]\n[blocks.a]\ntype="gain"\n[blocks.b]\ntype="gain"\n' >"$bad/cycle.toml"
printf '[graph]\nconnections = 3\n' >"$bad/not_list.toml"
printf '[graph]\nconnections = ["a -> b"]\n[blocks.a]\ntype = "sine"\nsample_rate_hz = 1e400\n[blocks.b]\ntype = "stats"\n' >"$bad/huge.toml"
printf '[graph]\nconnections = ["a -> b"]\n[blocks.a]\ntype = "sine\x01"\n[blocks.b]\ntype = "stats"\n' >"$bad/control.toml"
printf '\xff\xfe[graph]\n' >"$bad/binary.toml"
printf '[graph]\nchunk_size = 99999999999999999999\n' >"$bad/big_int.toml"
printf '[graph]\nconnections = ["a.out -> b.nosuch"]\n[blocks.a]\ntype="sine"\n[blocks.b]\ntype="stats"\n' >"$bad/port.toml"
# toml++ 3.3.0 reaches an "unreachable" branch on these (upstream #190, #295; the fuzzer found
# the second shape): the shipped build must still call them malformed.
printf 's = """\\\n\xc2\xa7"""\n' >"$bad/toml_issue_190.toml"
printf 'a = [1.0\xc7\xbf]\n' >"$bad/toml_unreachable.toml"
for f in "$bad"/*.toml; do
  expect 3 "$(basename "$f"):[0-9]+(:[0-9]+)?: error: " -- "$sf" validate "$f"
done

# ---- Malformed data: the file, row and column named, exit 1, nothing written.
data=$work/data
mkdir -p "$data"
printf 'x\n1\n2\n\x00\x01\x02\n' >"$data/nul.csv"
printf 'x\n1\n"2\n' >"$data/open_quote.csv"
{ printf 'x\n1\n'; head -c 300000 /dev/zero | tr '\0' '7'; printf '.5.5\n'; } >"$data/long_line.csv"
printf 'y,x\n1,2\n3\n' >"$data/short_row.csv"
for f in "$data"/*.csv; do
  expect 1 "$(basename "$f"):[0-9]+: " -- "$sf" run "$work/fifo_source.toml" --out "$data/out" --set "src.path=$f"
done
[[ ! -e $data/out/x.csv ]] && pass || fail "bad data left an output"

# ---- JSON outputs parse, whatever the messages hold (a tab and a quote in an error).
mkdir -p "$work/json_in"
printf 'x\n1\n2\n' >"$work/json_in/good.csv"
printf 'x\n1\n"a\tb""c"\n' >"$work/json_in/bad.csv"
"$sf" batch "$work/fifo_source.toml" --inputs "$work/json_in/*.csv" --out "$work/json_out" -q >/dev/null 2>&1
if /usr/bin/python3 -c 'import json, sys
runs = json.load(open(sys.argv[1]))
assert len(runs) == 2, runs
bad = [r for r in runs if r["status"] == "failed"]
assert len(bad) == 1 and "bad.csv" in bad[0]["error"], runs' "$work/json_out/summary.json"; then
  pass
else
  fail "summary.json is not valid JSON or lacks the failed run"
fi

# ---- Every shipped graph validates alone, or says exactly what to run first; a parameter file
# says it is one.
while IFS= read -r g; do
  out=$("$sf" validate "$g" 2>&1)
  code=$?
  if [[ $code -eq 0 ]] || grep -qE "needs another's output first: sensorflow run graphs/|this is a parameter file" <<<"$out"; then
    pass
  else
    fail "$g does not validate and does not say why: $(head -2 <<<"$out")"
  fi
done < <(find "$src/graphs" -name '*.toml' | sort)

echo "robustness: $passes passed, $failures failed"
[[ $failures -eq 0 ]]
