#!/usr/bin/env bash
# Fuzzes the graph loader (with the planner and every block's start()) and the CSV reader with
# libFuzzer, ASan and UBSan (Debian: clang, libfuzzer-14-dev), FUZZ_SECONDS per target (default
# 300: ten minutes for both). Needs the Release build's plugins (scripts/build.sh) for the graph
# target. The committed corpora in tests/fuzz/corpus/ seed each run; inputs found to add coverage
# go to build-fuzz/corpus-*/ (copy the ones worth keeping into the committed corpus), crashes to
# build-fuzz/crashes/, and the script fails if there was any. ctest replays the committed corpora.
set -euo pipefail
root=$(cd "$(dirname "$0")/.." && pwd)
out=${SENSORFLOW_FUZZ_DIR:-$root/build-fuzz}
seconds=${FUZZ_SECONDS:-300}
plugins=${SENSORFLOW_FUZZ_PLUGIN_DIR:-$root/build/lib/sensorflow/plugins}
cxx=${CXX_FUZZ:-clang++-14}
command -v "$cxx" >/dev/null || { echo "needs $cxx (apt-get install clang libfuzzer-14-dev)"; exit 2; }
[[ -d $plugins ]] || { echo "no plugins in $plugins: run scripts/build.sh first"; exit 2; }
mkdir -p "$out/crashes"
# -fno-sanitize=unreachable: toml++ 3.3.0 (Debian 12) reaches a __builtin_unreachable() in
# is_non_ascii_horizontal_whitespace() for some non-ASCII characters (upstream issues #190 and
# #295, fixed by PR #305 after 3.3.0). It is the library's, not ours; tests/robustness checks that
# the shipped build reports those inputs as malformed TOML.
flags=(-std=c++20 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined
       -fno-sanitize=unreachable
       -I"$root/framework/include" -I"$root/framework" -I/usr/include/eigen3 -DTOML_HEADER_ONLY=1
       # toml++'s internal assertions off, as in Debian's compiled library: one fires on a comment
       # right after '[' in a table header, which the parser then reports as the error it is.
       "-DTOML_ASSERT(expr)=static_assert(true)"
       -DSENSORFLOW_RELATIVE_PLUGIN_DIR=\"../lib/sensorflow/plugins\"
       -DSENSORFLOW_INSTALLED_PLUGIN_DIR=\"$plugins\" -DSENSORFLOW_FUZZ_PLUGIN_DIR=\"$plugins\")

runtime_sources=()
for f in "$root"/framework/runtime/*.cpp; do
  [[ $(basename "$f") == batch_mpi.cpp ]] || runtime_sources+=("$f")
done
echo "building the fuzz targets with $cxx"
"$cxx" "${flags[@]}" "$root/tests/fuzz/graph_loader_fuzz.cpp" "${runtime_sources[@]}" \
  -lboost_filesystem -ldl -lpthread -o "$out/graph_loader_fuzz" &
"$cxx" "${flags[@]}" -I"$root/plugins/sources" "$root/tests/fuzz/csv_reader_fuzz.cpp" \
  "$root/plugins/sources/csv_reader.cpp" -o "$out/csv_reader_fuzz" &
wait %1 || exit 1
wait %2 || exit 1

status=0
for target in ${FUZZ_TARGETS:-graph_loader csv_reader}; do
  corpus=${target%%_*}
  [[ $target == csv_reader ]] && corpus=csv
  mkdir -p "$out/corpus-$corpus"
  echo "fuzzing $target for $seconds s"
  (cd "$out" && ASAN_OPTIONS=detect_leaks=0 "./${target}_fuzz" -max_total_time="$seconds" \
    -timeout=10 -rss_limit_mb=4096 -max_len=65536 -print_final_stats=1 \
    -artifact_prefix="$out/crashes/${target}-" "$out/corpus-$corpus" \
    "$root/tests/fuzz/corpus/$corpus") 2>&1 | tail -25 || status=1
done
if compgen -G "$out/crashes/*" >/dev/null; then
  echo "crashes found:"
  ls -l "$out/crashes"
  status=1
fi
exit $status
