#!/usr/bin/env bash
# The seed study of docs/experiments.md section 3: the Temporal Bag-of-Words VPC tours
# (colour GIST 6,6,6,6 -> PCA 80 -> SOM 10x10 -> naive Bayes) trained with SOM seeds 0..7,
# everything else fixed, to show how much the tour figures owe to the map's seed.
#
#   experiments/tbow_seeds.sh [OUT_DIR]     (default: /tmp/placekit-experiments)
source "$(dirname "$0")/common.sh"
vpc_tours tours
for seed in 0 1 2 3 4 5 6 7; do
    pk train --data "$DATA/rooms6" --classes $VPC5 --descriptor gist --gist-orientations 6,6,6,6 \
        --codebook som:10x10 --integrate window:inf --seed $seed --out "$OUT/tbow-seed$seed.placekit" > /dev/null
    echo "### SOM seed $seed"
    pk eval --model "$OUT/tbow-seed$seed.placekit" "${tours[@]}" --sweep-window 1,50,inf \
        --json "$OUT/sweep-seed$seed.json"
done
