#!/usr/bin/env bash
# Offline smoothing and calibration (issue 27, items 4 and 2; docs/experiments.md, 5b): each run
# evaluated per frame, with the Bayes filter (forward only), and smoothed offline by
# forward-backward and Viterbi over the same transitions (p_stay), with `eval --smooth`.
#
#   experiments/smoothing.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# Reads ../shared/data (or $PLACEKIT_DATA), writes models, tours and JSON reports to OUT_DIR.
# About 10 minutes on 2 cores (the two --calibrate models train 4 and 5 extra times).
source "$(dirname "$0")/common.sh"
SP="--descriptor pyramid-centrist --classifier svm:rbf --scale"

echo "## VPC virtual tours (rooms6/test photographs on the six homes' timelines), rooms5 models"
vpc_tours tours
vpc_tours dwell dwell5- --dwell 5
# the mean class accuracy over the six homes (the last column), per frame (without the
# filter), filtered, smoothed and on Viterbi's path
for name in centrist-nb sp-svm centrist-nb-cal sp-svm-cal; do
    case $name in
        centrist-nb) opts="" ;;
        sp-svm) opts="$SP" ;;
        centrist-nb-cal) opts="--calibrate" ;;
        sp-svm-cal) opts="$SP --calibrate" ;;
    esac
    [ -f "$OUT/rooms5-$name.placekit" ] ||
        pk train --data "$DATA/rooms6" --classes $VPC5 --out "$OUT/rooms5-$name.placekit" $opts >/dev/null
    for p in 0.99 0.9; do
        echo "### $name, p_stay $p, one photograph a frame"
        pk eval --model "$OUT/rooms5-$name.placekit" "${tours[@]}" --p-stay $p --smooth \
            --json "$OUT/smooth-tours-$name-$p.json" | grep "^with\|^smoothed\|^Viterbi\|^mean class"
        echo "### $name, p_stay $p, each photograph held 5 frames"
        pk eval --model "$OUT/rooms5-$name.placekit" "${dwell[@]}" --p-stay $p --smooth \
            --json "$OUT/smooth-dwell-$name-$p.json" | grep "^with\|^smoothed\|^Viterbi\|^mean class"
    done
done

echo "## calibration of the posteriors (NLL, ECE over 15 bins), the six one-photograph tours pooled"
for name in centrist-nb sp-svm centrist-nb-cal sp-svm-cal; do
    echo "### $name"
    pk eval --model "$OUT/rooms5-$name.placekit" "${tours[@]}" | grep "^  "
done

echo "## Freiburg 079 log, single-shot (train on x < median, test on the rest), Mozos + AdaBoost"
C=$DATA/laser/carmen
for p in 0.99 0.9 "0.99 --calibrate"; do
    echo "### p_stay $p"
    pk eval --protocol single-shot --laser-log "$C/freiburg-079-corrected.log.gz" \
        --labels "$C/freiburg-079-place-labels.csv" --split x:median --p-stay $p --smooth \
        --json "$OUT/smooth-079-${p// /}.json" | grep "^overall\|^single\|^with\|^smoothed\|^Viterbi\|^  "
done
