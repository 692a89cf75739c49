#!/usr/bin/env bash
# Regenerates the kernel-SVM speed and kernel-map figures (docs/benchmarks.md "Kernel SVMs",
# docs/experiments.md section 4 "Kernel maps"):
#
#   experiments/kernel_svm.sh [OUT_DIR] [BASE_COMMIT]   (defaults: /tmp/placekit-experiments, 4b1bf82)
#
# 1. Accuracy of the explicit χ² and intersection maps (Vedaldi & Zisserman 2012) + linear
#    SVM (C = 10) against the exact kernels, spatial-pyramid CENTRIST histograms, 15-scene and
#    rooms6 fixed splits (γ by CV for the exact χ² kernel, C by CV for the intersection).
# 2. CRFH + χ² SVM training on rooms6 (γ by 5-fold CV, the README's command), end to end, two
#    threads: this build against BASE_COMMIT (the last commit before the inverted index),
#    built in a temporary worktree, one after the other on the same machine; then both
#    models classify 100 kitchen photographs on one thread (the issue's measurement).
# 3. The prediction benchmark (`cargo bench --bench kernel_svm`, one thread).
# About 40 minutes on 2 cores (most of it the base build and its CRFH training). ONLY=23
# runs sections 2 and 3 only, and so on.
source "$(dirname "$0")/common.sh"
BASE=${2:-4b1bf82}
ONLY=${ONLY:-123}
mean() { awk '/mean class/ {print $4}'; }
RAW="--descriptor pyramid-centrist"

if [[ $ONLY == *1* ]]; then
echo "## 1. kernel maps against exact kernels (mean class accuracy, fixed splits)"
for set in scene15 rooms6; do
    echo "### $set"
    echo "exact chi2 (exp, gamma by CV):            $(pk eval --protocol train-test --data "$DATA/$set" $RAW --classifier svm:chi2 | mean)"
    echo "exact intersection (C by CV):             $(pk eval --protocol train-test --data "$DATA/$set" $RAW --classifier svm:intersection --c-grid 0.1,1,10,100 | mean)"
    echo "chi2 map, order 1 + linear, C = 10:       $(pk eval --protocol train-test --data "$DATA/$set" $RAW --classifier svm:chi2-map --map-order 1 --C 10 | mean)"
    echo "intersection map, order 1 + linear, C = 10: $(pk eval --protocol train-test --data "$DATA/$set" $RAW --classifier svm:intersection-map --map-order 1 --C 10 | mean)"
done
fi

if [[ $ONLY == *2* ]]; then
echo "## 2. CRFH + chi2 training on rooms6, this build against $BASE (2 threads)"
WT=$(mktemp -d)
git worktree add --detach "$WT/base" "$BASE" >/dev/null 2>&1
(cd "$WT/base" && cargo build --release --locked -q -p placekit-cli)
train() { RAYON_NUM_THREADS=2 "$1" --quiet train --data "$DATA/rooms6" --descriptor crfh --classifier svm:chi2 --C 100 --gamma cv --out "$2"; }
for who in base new; do
    bin=./target/release/placekit; [ $who = base ] && bin="$WT/base/target/release/placekit"
    start=$(date +%s.%N); train "$bin" "$OUT/crfh-$who.placekit"; end=$(date +%s.%N)
    echo "$who: $(echo "$end - $start" | bc) s"
done
# The two builds write different model formats (the base's cannot read this build's), so each
# classifies with its own model: the same answers and probabilities mean the same model.
ls "$DATA/rooms6/test/kitchen" | sort | head -100 | sed "s|^|$DATA/rooms6/test/kitchen/|" > "$OUT/kitchen100.txt"
for who in base new; do
    bin=./target/release/placekit; [ $who = base ] && bin="$WT/base/target/release/placekit"
    start=$(date +%s.%N)
    RAYON_NUM_THREADS=1 "$bin" classify --model "$OUT/crfh-$who.placekit" --list - --no-filter < "$OUT/kitchen100.txt" > "$OUT/kitchen-$who.csv"
    end=$(date +%s.%N)
    echo "$who: 100 frames in $(echo "$end - $start" | bc) s (model load included)"
done
# Later builds add a status column: the first seven (frame to filtered_posterior) are compared.
cmp <(cut -d, -f1-7 "$OUT/kitchen-base.csv") <(cut -d, -f1-7 "$OUT/kitchen-new.csv") \
    && echo "the two outputs are identical (answers and probabilities)"
# A base that writes this build's format must write the very same bytes.
cmp -s "$OUT/crfh-base.placekit" "$OUT/crfh-new.placekit" && echo "the two model files are identical"
git worktree remove --force "$WT/base"; rm -rf "$WT"
fi

if [[ $ONLY == *3* ]]; then
echo "## 3. prediction paths (one thread)"
cargo bench -q -p placekit --bench kernel_svm 2>/dev/null | grep -v "^$"
fi
