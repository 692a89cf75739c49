#!/usr/bin/env bash
# Regenerates every VPC-system figure of docs/experiments.md.
#
#   experiments/vpc.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# Reads ../shared/data (or $PLACEKIT_DATA), writes models, tours, JSON reports and timeline
# plots to OUT_DIR (never into the repository), and prints the tables.
source "$(dirname "$0")/common.sh"

echo "## 15-scene: spatial CENTRIST + per-window k-means (K=50) + naive Bayes, fixed split"
pk eval --protocol train-test --data "$DATA/scene15" --json "$OUT/scene15.json" --confusion
for seed in 1 2; do
    echo "## 15-scene, k-means seed $seed"
    pk eval --protocol train-test --data "$DATA/scene15" --seed $seed | tail -2
done

echo "## rooms6 (6 classes)"
pk eval --protocol train-test --data "$DATA/rooms6" --json "$OUT/rooms6.json" --confusion
echo "## rooms6, the 5 VPC categories"
pk eval --protocol train-test --data "$DATA/rooms6" --classes $VPC5 --json "$OUT/rooms5.json"

echo "## design variants on both sets (mean class accuracy)"
for opt in "" "--no-sobel" "--drop-extremes" "--k 25" "--k 100" "--prior empirical --alpha 0.1"; do
    a=$(pk eval --protocol train-test --data "$DATA/scene15" $opt | awk '/mean class/ {print $4}')
    b=$(pk eval --protocol train-test --data "$DATA/rooms6" $opt | awk '/mean class/ {print $4}')
    echo "options [${opt:-defaults}]  scene15: $a  rooms6: $b"
done

echo "## virtual tours: the 6 VPC homes' timelines filled with rooms6/test photographs"
pk train --data "$DATA/rooms6" --classes $VPC5 --out "$OUT/rooms5.placekit"
vpc_tours tours
pk eval --model "$OUT/rooms5.placekit" "${tours[@]}" --json "$OUT/tours.json" --plot "$OUT/home.png"

echo "## the same tours, each photograph held for 10 frames (correlated views)"
vpc_tours dwell dwell10- --dwell 10
pk eval --model "$OUT/rooms5.placekit" "${dwell[@]}" --json "$OUT/tours-dwell10.json"

echo "## filter strength p_stay on the six tours (mean over homes of the mean class accuracy)"
for p in 0.5 0.9 0.99 0.999; do
    r=$(pk eval --model "$OUT/rooms5.placekit" "${tours[@]}" --p-stay $p | awk '/mean class/ {v=$NF} END {print v}')
    r10=$(pk eval --model "$OUT/rooms5.placekit" "${dwell[@]}" --p-stay $p | awk '/mean class/ {v=$NF} END {print v}')
    echo "p_stay $p: tours $r %, dwell-10 tours $r10 %"
done
echo "outputs in $OUT"
