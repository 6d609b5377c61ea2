#!/usr/bin/env bash
# `sensorflow batch` under mpirun on this machine (3 ranks: one coordinator, two workers) must
# produce the same summary as the thread-pool run, failures included.
set -uo pipefail
sf=$(realpath "$1")
mpirun=$2
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
cd "$work"
export OMPI_ALLOW_RUN_AS_ROOT=1 OMPI_ALLOW_RUN_AS_ROOT_CONFIRM=1 OMPI_MCA_rmaps_base_oversubscribe=1
mkdir in
for i in $(seq 1 9); do
  awk -v n=$((5000 * i)) -v k="$i" 'BEGIN { print "t,x"; for (j = 0; j < n; j++) printf "%d,%.6f\n", j, cos(j * 0.003 * k) }' >"in/r$i.csv"
done
printf 't,x\n0,1\n1,nope\n' >in/broken.csv
cat >graph.toml <<'TOML'
[graph]
connections = ["src.x -> k.in", "k.out -> st.in", "k.out -> f.x"]
[blocks.src]
type = "csv_source"
path = "in/r1.csv"
columns = ["x"]
sample_rate_hz = 100.0
[blocks.k]
type = "gain"
[blocks.st]
type = "stats"
[blocks.f]
type = "csv_sink"
path = "y.csv"
columns = ["x"]
TOML
"$sf" batch graph.toml --inputs 'in/*.csv' --sweep k.k=0.5,3 -j 2 --out threads -q >/dev/null 2>&1
threads_rc=$?
"$mpirun" --oversubscribe -np 3 "$sf" batch graph.toml --inputs 'in/*.csv' --sweep k.k=0.5,3 --out mpi -q >mpi.log 2>&1
mpi_rc=$?
failures=0
[[ $threads_rc -eq 1 ]] || { echo "FAIL: thread-pool batch exited $threads_rc, not 1 (one broken input)"; failures=$((failures + 1)); }
[[ $mpi_rc -ne 0 ]] || { echo "FAIL: the MPI batch hid the broken input (exit 0)"; failures=$((failures + 1)); }
# Same rows apart from timings and the output folder's name.
strip() { awk -F, 'BEGIN { OFS = "," } { $5 = ""; sub(/^[a-z]+\//, "", $7); print }' "$1"; }
if ! diff <(strip threads/summary.csv) <(strip mpi/summary.csv); then
  echo "FAIL: MPI summary differs from the thread-pool summary"
  failures=$((failures + 1))
fi
for f in threads/r*/*/y.csv; do
  cmp -s "$f" "mpi/${f#threads/}" || { echo "FAIL: $f differs"; failures=$((failures + 1)); }
done
[[ $(grep -c ',ok,' mpi/summary.csv) -eq 18 ]] || { echo "FAIL: not all 18 good runs completed under MPI"; cat mpi.log; failures=$((failures + 1)); }
if [[ $failures -eq 0 ]]; then echo "mpi: 4 passed, 0 failed"; fi
[[ $failures -eq 0 ]]
