#!/usr/bin/env bash
# Regenerates the Temporal Bag-of-Words figures of docs/experiments.md.
#
#   experiments/tbow.sh [OUT_DIR]     (default: /tmp/placekit-experiments; run vpc.sh first
#                                      or let this script build the VPC tours itself)
#
# Reads ../shared/data (or $PLACEKIT_DATA); writes models, tours, JSON and plots to OUT_DIR.
source "$(dirname "$0")/common.sh"
GIST=(--descriptor gist --gist-orientations 6,6,6,6)     # the paper: 4 scales x 6 orientations, colour
GCEN=(--descriptor global-centrist)

echo "## single frames (L = 1): signature -> SOM -> naive Bayes, per map size"
for S in 5 10 15 20; do
    for sig in gist gcen; do
        if [ $sig = gist ]; then args=("${GIST[@]}"); else args=("${GCEN[@]}"); fi
        a=$(pk eval --protocol train-test --data "$DATA/scene15" "${args[@]}" --codebook som:${S}x${S} --no-filter | awk '/mean class/ {print $4}')
        b=$(pk eval --protocol train-test --data "$DATA/rooms6" "${args[@]}" --codebook som:${S}x${S} --no-filter | awk '/mean class/ {print $4}')
        echo "S=$S $sig  scene15: $a  rooms6: $b"
    done
done

echo "## VPC virtual tours: accuracy against L, per map size and signature"
vpc_tours tours
for S in 5 10 15 20; do
    for sig in gist gcen; do
        if [ $sig = gist ]; then args=("${GIST[@]}"); else args=("${GCEN[@]}"); fi
        pk train --data "$DATA/rooms6" --classes $VPC5 "${args[@]}" --codebook som:${S}x${S} \
            --integrate window:inf --out "$OUT/tbow-$sig-$S.placekit"    # prints PCA variance, SOM errors
        echo "### $sig, SOM ${S}x${S}"
        pk eval --model "$OUT/tbow-$sig-$S.placekit" "${tours[@]}" --sweep-window 1,5,10,20,50,100,inf \
            --json "$OUT/sweep-vpc-$sig-$S.json" --plot "$OUT/sweep-vpc-$sig-$S.png"
    done
done
pk describe-model "$OUT/tbow-gist-15.placekit" --umatrix "$OUT/umatrix-gist-15.png" | grep -E "codebook|U-matrix"

echo "## COLD virtual tours (9 cloudy sequences): offices -> Office, kitchens -> Kitchen (15-scene photographs)"
MAP=1PO-A=Office,1PO-B=Office,2PO-A=Office,2PO-B=Office,2PO=Office,2PO1-A=Office,2PO2-A=Office,LO-A=Office,KT=Kitchen,KT-B=Kitchen
INDOOR=Bedroom,Kitchen,LivingRoom,Office,Store,Industrial
cold=()
for lst in "$DATA"/sequences/cold-labels/*/*/localization/places.lst; do
    name=$(echo "$lst" | awk -F/ '{print $(NF-3)"-"$(NF-2)}')
    pk make-tour --labels "$lst" --images "$DATA/scene15/test" --map $MAP --filler Bedroom,LivingRoom,Store,Industrial \
        --out "$OUT/cold-$name.csv" --seed 7 > /dev/null
    cold+=(--sequence "$OUT/cold-$name.csv")
done
for sig in gist gcen; do
    if [ $sig = gist ]; then args=("${GIST[@]}"); else args=("${GCEN[@]}"); fi
    pk train --data "$DATA/scene15" --classes $INDOOR "${args[@]}" --codebook som:15x15 --integrate window:inf \
        --out "$OUT/cold-$sig-15.placekit" > /dev/null
    echo "### $sig, SOM 15x15 (scored: Office, Kitchen frames)"
    pk eval --model "$OUT/cold-$sig-15.placekit" "${cold[@]}" --classes Office,Kitchen --sweep-window 1,5,10,20,50,100,inf \
        --json "$OUT/sweep-cold-$sig-15.json" --plot "$OUT/sweep-cold-$sig-15.png"
done
echo "outputs in $OUT"
