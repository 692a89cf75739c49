#!/usr/bin/env bash
# Fuzzes every target for a number of runs (default 10^7) or seconds, with a memory limit,
# seeded from ../shared/data. Usage: fuzz/run.sh [RUNS] [SECONDS] [TARGET...]
# Runs in libFuzzer's fork mode and goes on past crashes, out-of-memory and timeouts (each is
# saved under artifacts/TARGET/); the full log is fuzz/fuzz-TARGET.log.
# Needs cargo-fuzz (installed here if missing) and the nightly toolchain.
set -euo pipefail
cd "$(dirname "$0")"
RUNS=${1:-10000000}
SECS=${2:-3600}
shift 2 || true
TARGETS=("$@")
[ ${#TARGETS[@]} -eq 0 ] && TARGETS=(model_file sequence_files laser_logs spec_strings decode_describe ros2_bags config_files)
DATA=${PLACEKIT_DATA:-../../shared/data}
command -v cargo-fuzz >/dev/null || cargo install cargo-fuzz --locked
seed() { # target -> corpus folder, filled once from the real data
  local t=$1 c=corpus/$1
  mkdir -p "$c"
  [ -n "$(ls -A "$c")" ] && return
  case $t in
    model_file) # small models of each kind (naive Bayes, SOM, SVM, boosting), the first byte 1
      local m=$c.models; rm -rf "$m"; mkdir -p "$m"
      cargo run -q --release --manifest-path ../Cargo.toml -- demo --quiet --out "$m/demo" >/dev/null
      local pk=(cargo run -q --release --manifest-path ../Cargo.toml --)
      "${pk[@]}" train --quiet --data "$m/demo/train" --k 2 --grid 1 --out "$m/nb.placekit" >/dev/null
      "${pk[@]}" train --quiet --data "$m/demo/train" --descriptor global-centrist --codebook som:3x3 --out "$m/som.placekit" >/dev/null
      "${pk[@]}" train --quiet --data "$m/demo/train" --descriptor global-centrist --classifier svm:linear --out "$m/svm.placekit" >/dev/null
      "${pk[@]}" train --quiet --laser-log "$m/demo/laser-tour.txt" --classifier boost --rounds 5 --out "$m/boost.placekit" >/dev/null
      # and the fixtures of the older formats (3 and 5: postcard in the PLACEKIT envelope).
      cp ../crates/placekit/tests/fixtures/format*.placekit "$m/"
      for f in "$m"/*.placekit; do { printf '\x01'; cat "$f"; } > "$c/$(basename "$f")"; done
      rm -rf "$m" ;;
    sequence_files)
      i=0
      for f in $(find "$DATA/sequences" -name label.txt | head -3); do { printf '\x01'; cat "$f"; } > "$c/vpc$i"; i=$((i+1)); done
      for f in $(find "$DATA/sequences" -name places.lst | head -3); do { printf '\x02'; head -200 "$f" || true; } > "$c/cold$i"; i=$((i+1)); done
      printf '\x00path,label,segment\na.jpg,kitchen,0\nb.jpg,,1\n' > "$c/csv" ;;
    laser_logs)
      i=0
      for f in $(find "$DATA/laser" -name '*.log.gz' | head -2); do { printf '\x00'; zcat "$f" | head -300 || true; } > "$c/carmen$i"; i=$((i+1)); done
      for f in $(find "$DATA/laser" -name '*.txt' | head -3); do { printf '\x01'; head -50 "$f" || true; } > "$c/dr$i"; i=$((i+1)); done ;;
    spec_strings)
      printf 'Lxx(8,28)+Lxy(8,28)+Lyy(8,28)+Lxx(2,28)+Lxy(2,28)+Lyy(2,28)' > "$c/default"
      printf 'Lx(1,8)+Ly(1,8)' > "$c/first"; printf 'Lw(4,16)+Lap(4,16)+Det(2,8)' > "$c/other"
      i=0
      for v in kmeans som:15x15 som:15 svm:chi2 svm:hik boost:ovr window:50 window:inf bayes cv 0.125 0.95 auto none; do
        printf '%s' "$v" > "$c/param$i"; i=$((i+1))
      done ;;
    decode_describe)
      for f in $(find "$DATA/rooms6" -name '*.jpg' | head -20) $(find "$DATA/laser" -name '*.png' | head -5) $(find "$DATA/reference-vectors" -name '*.p?m' | head -3); do cp "$f" "$c/"; done ;;
    config_files) # the documented configurations and their keys one by one
      printf 'descriptor = "gist"\ncodebook = "som:15x15"\nC = 10\nintegrate = "window:50"\n' > "$c/tbow"
      printf 'descriptor = "hoc"\nhoc-layer = 1\nhoc-long-range = true\nc-grid = [0.001, 1, 1000]\nfolds-by = "blocks"\ncv-score = "votes"\n' > "$c/hoc"
      printf 'descriptor = "combination"\ncombine = ["mozos", "hoc"]\nhoc-layer = 1\npower = [1, 0.5]\n' > "$c/both"
      printf 'p-stay = nan\nk = 8\nseed = 3\ngist-orientations = [6, 6, 6, 6]\nsom-training = "batch"\n' > "$c/misc"
      cargo run -q --release --manifest-path ../Cargo.toml -- demo --quiet --out "$c.demo" >/dev/null
      cargo run -q --release --manifest-path ../Cargo.toml -- describe-model --config "$c.demo/model.placekit" > "$c/recorded" 2>/dev/null || rm -f "$c/recorded"
      rm -rf "$c.demo" ;;
    ros2_bags) # small bags placekit writes: grey and compressed images, DR scans
      local pk=(cargo run -q --release --manifest-path ../Cargo.toml --)
      local imgs=($(find "$DATA/rooms6" -name '*.jpg' | sort | head -2))
      "${pk[@]}" make-bag "${imgs[@]}" --encoding mono8 --out "$c/mono8.mcap" >/dev/null
      "${pk[@]}" make-bag "${imgs[@]}" --out "$c/jpeg.mcap" >/dev/null
      zcat "$DATA/laser/carmen/freiburg-079-corrected.log.gz" | head -205 > "$c.log" || true
      "${pk[@]}" make-bag --laser-log "$c.log" --out "$c/scans.mcap" >/dev/null
      rm -f "$c.log" ;;
  esac
}
for t in "${TARGETS[@]}"; do
  seed "$t"
  echo "== $t: up to $RUNS runs or $SECS s"
  cargo +nightly fuzz run "$t" "corpus/$t" -- -runs="$RUNS" -max_total_time="$SECS" -rss_limit_mb=2048 -timeout=10 -print_final_stats=1 \
    -fork=1 -ignore_crashes=1 -ignore_ooms=1 -ignore_timeouts=1 2>&1 | tee "fuzz-$t.log" | grep -E "^#|INFO: fuzzed|crash-|oom-|timeout-|stat::" | tail -25
  ls "artifacts/$t" 2>/dev/null | sed "s/^/  artifact: /" || true
done
