#!/usr/bin/env bash
# Regenerates the laser figures of docs/experiments.md (section 5): exploratory room
# categorization on simulated R2V apartments, single-shot categorization on the Freiburg 101
# labelled map and the real Freiburg 079 log, simulation to real, and temporal integration along
# the 079 log and simulated cross-room tours.
#
#   experiments/laser.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# Simulated data is written to OUT_DIR/laser (never into the repository). ~1 hour on 2 cores,
# about half of it the HoC trials (every scan's HoC is computed once per run).
source "$(dirname "$0")/common.sh"
L="$OUT/laser"
mkdir -p "$L"
PLANS="$DATA/laser/floorplans-r2v/plans"
MAPS="$DATA/laser/labelled-maps-ipa/place-labelled"
LOG="$DATA/laser/carmen/freiburg-079-corrected.log.gz"
LABELS="$DATA/laser/carmen/freiburg-079-place-labels.csv"
DR4=living_room,corridor,bathroom,bedroom

echo "## simulated Domestic Rooms: every living room, corridor, bathroom and bedroom of the first"
echo "## 120 R2V plans toured on its own (Hokuyo URG-04LX, doors closed, 10 Hz, 30 scans per m²)"
rm -rf "$L/r2v-rooms" "$L/r2v-rooms5"
pk simulate --plans "$PLANS" --limit 120 --out "$L/r2v-rooms" --gzip --seed 1
echo "## the same plans with kitchens as a fifth category"
pk simulate --plans "$PLANS" --limit 120 --out "$L/r2v-rooms5" --gzip --seed 1 \
    --categories $DR4,kitchen

echo "## the decision list's order, chosen once on validation scans (the paper's parameter step)"
pk train --laser-log "$L/r2v-rooms" --classes $DR4 --scan-stride 5 --calibration-folds 0 \
    --out "$L/r2v-mozos.placekit" | tail -1
ORDER=$(pk describe-model "$L/r2v-mozos.placekit" | sed -n 's/.*decision list \([^,]*\), .*/\1/p' \
    | sed 's/ > /,/g' | cut -d, -f1-3)
echo "order: $ORDER"

echo "## exploratory RC, Mozos features + AdaBoost, majority vote over each room's scans, 1000 trials"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision vote \
    --trials 1000 --scan-stride 5 --calibration-folds 0 --boost-order "$ORDER" \
    --json "$L/exploratory-mozos-vote.json"
echo "## the same, 10 trials, each choosing its own decision-list order on its training rooms"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision vote \
    --trials 10 --scan-stride 5 --calibration-folds 0
echo "## exploratory RC, Mozos features, room summary (mean and sd) + linear SVM, C by 4-fold CV"
echo "## (the defaults: blocked folds scoring votes, the room summaries' default)"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision summary \
    --classifier svm:linear --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --trials 1000 \
    --json "$L/exploratory-mozos-summary.json"
echo "## the same with the grid's best C (the default before 2026-12-24: the one-SE rule since)"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision summary \
    --classifier svm:linear --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --trials 1000 --c-rule best
echo "## the same with shuffled folds, and with folds scoring posteriors (single scans' default)"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision summary \
    --classifier svm:linear --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --trials 1000 --folds-by shuffled
for by in blocks shuffled; do
    pk eval --protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --room-decision summary \
        --classifier svm:linear --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --trials 1000 --folds-by $by \
        --cv-score posteriors
done
echo "## the same with kitchens (5 categories)"
pk eval --protocol exploratory --laser-log "$L/r2v-rooms5" --classes $DR4,kitchen \
    --room-decision summary --classifier svm:linear --c-grid 0.01,0.1,1,10,100,1000 --folds 4 \
    --trials 1000 --cv-score votes --folds-by shuffled --json "$L/exploratory5-mozos-summary.json"
pk compare "$L/exploratory-mozos-vote.json" "$L/exploratory-mozos-summary.json"

echo "## single-shot RC, real Freiburg 079 log: train on scans with x < median, test on the rest"
pk eval --protocol single-shot --laser-log "$LOG" --labels "$LABELS" --split x:median \
    --confusion --json "$L/b79-single-shot.json" --map "$L/b79-map.png" --plot "$L/b79-timeline.png"
echo "## its windows and the Bayes filter along the test half"
pk train --laser-log "$LOG" --labels "$LABELS" --split x:median --out "$L/b79-left.placekit" | tail -1
pk eval --model "$L/b79-left.placekit" --laser-log "$LOG" --labels "$LABELS" --split x:median \
    --part above --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto

echo "## single-shot RC, Freiburg 101 labelled map: 4000 random poses (360-degree sensor, 30 m)"
pk simulate --map "$MAPS/training_Fr101.png" --tour random-poses --scans 4000 --sensor 360 \
    --out "$L/fr101" --seed 3
pk eval --protocol single-shot --laser-log "$L/fr101/training_Fr101.txt" --split x:median \
    --confusion --json "$L/b101-single-shot.json" --map "$L/b101-map.png"

echo "## simulation to real: train on random poses in the nine labelled maps with the 079 log's"
echo "## sensor (SICK, 360 beams over 180 degrees), test on the real 079 log"
rm -rf "$L/maps-sick"
MAPARGS=()
for m in "$MAPS"/training_*.png; do MAPARGS+=(--map "$m"); done
pk simulate "${MAPARGS[@]}" --tour random-poses --scans 3000 --sensor sick-0.5 \
    --geometry-from "$LOG" --out "$L/maps-sick" --seed 4
MAPLOGS=()
for f in "$L/maps-sick"/*.txt; do MAPLOGS+=(--laser-log "$f"); done
pk eval --protocol single-shot "${MAPLOGS[@]}" --test-laser-log "$LOG" --test-labels "$LABELS" \
    --classes corridor,doorway,room --scan-stride 2 --confusion --json "$L/sim2real.json"

echo "## temporal integration along simulated cross-room tours of 20 other apartments"
rm -rf "$L/tours" "$L/r2v-rooms-open"
pk simulate --plans "$PLANS" --skip 120 --limit 20 --tour cross-room --visits 15 --out "$L/tours" \
    --gzip --seed 5
TOURS=()
for f in "$L/tours"/*.txt.gz; do TOURS+=(--laser-log "$f"); done
echo "## trained on the closed-door room tours (DR protocol)"
pk train --laser-log "$L/r2v-rooms" --classes $DR4 --scan-stride 5 --boost-order "$ORDER" \
    --out "$L/r2v-closed.placekit" | tail -1
pk eval --model "$L/r2v-closed.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto
echo "## trained on room tours with the doors open"
pk simulate --plans "$PLANS" --limit 120 --out "$L/r2v-rooms-open" --gzip --seed 1 --doors-open
pk train --laser-log "$L/r2v-rooms-open" --classes $DR4 --scan-stride 5 \
    --out "$L/r2v-open.placekit" | tail -1
pk eval --model "$L/r2v-open.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto --json "$L/tours-open.json"
echo "## the same with shuffled folds (the decision list's order they choose differs)"
pk train --laser-log "$L/r2v-rooms-open" --classes $DR4 --scan-stride 5 --folds-by shuffled \
    --out "$L/r2v-open-shuffled.placekit" | tail -1
pk eval --model "$L/r2v-open-shuffled.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto
echo "## HoC layer 1 (no library), every 10th scan, the dual CD solver"
pk train --laser-log "$L/r2v-rooms-open" --classes $DR4 --scan-stride 10 --descriptor hoc \
    --hoc-layer 1 --svm-solver cd --out "$L/r2v-open-hoc1.placekit" | tail -1
pk eval --model "$L/r2v-open-hoc1.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto
echo "## the same with the grid's best C (the default before 2026-12-24)"
pk train --laser-log "$L/r2v-rooms-open" --classes $DR4 --scan-stride 10 --descriptor hoc \
    --hoc-layer 1 --svm-solver cd --c-rule best --out "$L/r2v-open-hoc1-best.placekit" | tail -1
pk eval --model "$L/r2v-open-hoc1-best.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto

echo "## === Uršič et al.'s own system: sHoP part libraries and the Histogram of Compositions ==="
echo "## libraries learned from 60 OTHER apartments (plans 200-259), at most 10 000 scans each"
rm -rf "$L/r2v-lib-rooms"
pk simulate --plans "$PLANS" --skip 200 --limit 60 --out "$L/r2v-lib-rooms" --gzip --seed 7
for n in 80 200 500; do
    pk learn-parts --laser-log "$L/r2v-lib-rooms" --max-scans 10000 --layer3-parts $n \
        --out "$L/lib-l3-$n.json" --picture "$L/lib-l3-$n.png"
done
echo "## exploratory RC with HoC + linear SVM (C by 4-fold CV), layers 0, 1, 2, 3 (80 / 200 / 500)"
HOC=(--protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --descriptor hoc --trials 1000)
pk eval "${HOC[@]}" --hoc-layer 0 --json "$L/exploratory-hoc-l0.json"
pk eval "${HOC[@]}" --hoc-layer 1 --json "$L/exploratory-hoc-l1.json"
pk eval "${HOC[@]}" --hoc-layer 2 --parts "$L/lib-l3-200.json" --json "$L/exploratory-hoc-l2.json"
echo "## the types pooled (an ablation: one bin per region for every type of the layer)"
pk eval "${HOC[@]}" --hoc-layer 2 --parts "$L/lib-l3-200.json" --hoc-types pooled
pk eval "${HOC[@]}" --hoc-layer 3 --parts "$L/lib-l3-200.json" --hoc-types pooled
echo "## layer 3 (500 parts) with folds scoring posteriors instead of votes (the default before 2026-12-24)"
pk eval "${HOC[@]}" --hoc-layer 3 --parts "$L/lib-l3-500.json" --cv-score posteriors
echo "## layers 0, 1 and 3 (500 parts) with the grid's best C (the default before 2026-12-24)"
pk eval "${HOC[@]}" --hoc-layer 0 --c-rule best
pk eval "${HOC[@]}" --hoc-layer 1 --c-rule best
pk eval "${HOC[@]}" --hoc-layer 3 --parts "$L/lib-l3-500.json" --c-rule best
for n in 80 200 500; do
    pk eval "${HOC[@]}" --hoc-layer 3 --parts "$L/lib-l3-$n.json" --json "$L/exploratory-hoc-l3-$n.json"
done
echo "## beyond the paper: Mozos + HoC, each part's room summary, one linear SVM"
BOTH=(--protocol exploratory --laser-log "$L/r2v-rooms" --classes $DR4 --descriptor combination --combine mozos,hoc --trials 1000)
pk eval "${BOTH[@]}" --hoc-layer 3 --parts "$L/lib-l3-500.json"
pk eval "${BOTH[@]}" --hoc-layer 1
echo "## the t-test matrix (Fig. 8 c): accuracy above the diagonal, mean success rate below"
pk compare "$L/exploratory-hoc-l0.json" "$L/exploratory-hoc-l1.json" "$L/exploratory-hoc-l2.json" \
    "$L/exploratory-hoc-l3-80.json" "$L/exploratory-hoc-l3-200.json" "$L/exploratory-hoc-l3-500.json" \
    "$L/exploratory-mozos-summary.json"
pk describe --laser-log "$L/r2v-rooms/living_room" --descriptor hoc --hoc-layer 3 \
    --parts "$L/lib-l3-200.json" --picture "$L/parts-living-room.png" --scan 40 2>/dev/null \
    || pk describe --laser-log "$(ls "$L"/r2v-rooms/living_room/*.gz | head -1)" --descriptor hoc \
        --hoc-layer 3 --parts "$L/lib-l3-200.json" --picture "$L/parts-living-room.png" --scan 40

echo "## single-shot RC with the long-range HoC (36 regions), layer 3, 200 parts; the library"
echo "## learned from the simulated SICK scans of the nine labelled maps"
pk learn-parts "${MAPLOGS[@]}" --long-range --max-scans 10000 --out "$L/lib-long.json"
pk eval --protocol single-shot --laser-log "$LOG" --labels "$LABELS" --split x:median \
    --descriptor hoc --hoc-long-range --parts "$L/lib-long.json" --confusion \
    --json "$L/b79-hoc.json" --map "$L/b79-hoc-map.png"
pk eval --protocol single-shot --laser-log "$L/fr101/training_Fr101.txt" --split x:median \
    --descriptor hoc --hoc-long-range --parts "$L/lib-long.json" --confusion --json "$L/b101-hoc.json"
echo "## the 079 split with the long-range HoC of layers 0 and 1 (no library needed), every 2nd scan"
for layer in 0 1; do
    pk eval --protocol single-shot --laser-log "$LOG" --labels "$LABELS" --split x:median \
        --descriptor hoc --hoc-layer $layer --hoc-long-range --scan-stride 2 | grep "overall" | head -1
done
echo "## HoC per-scan probabilities through the Bayes filter and windows: 079 log (test half)"
pk train --laser-log "$LOG" --labels "$LABELS" --split x:median --descriptor hoc --hoc-long-range \
    --parts "$L/lib-long.json" --out "$L/b79-hoc-left.placekit" | tail -1
pk eval --model "$L/b79-hoc-left.placekit" --laser-log "$LOG" --labels "$LABELS" --split x:median \
    --part above --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto
echo "## ... and the cross-room tours (a layer-3 HoC model trained on the open-door room tours)"
# (8 500 training scans of 4 800 values: the linear dual coordinate-descent solver and C up to
# 1, about 40 minutes on 2 cores; SMO, or C up to 1000, take hours)
pk train --laser-log "$L/r2v-rooms-open" --classes $DR4 --scan-stride 10 --descriptor hoc \
    --hoc-layer 3 --parts "$L/lib-l3-200.json" --svm-solver cd --c-grid 0.01,0.1,1 \
    --out "$L/r2v-open-hoc.placekit" | tail -1
pk eval --model "$L/r2v-open-hoc.placekit" "${TOURS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto --json "$L/tours-open-hoc.json"

echo "## === issue 25: the part hierarchy on the 079 log, diagnosed (docs/experiments.md) ==="
echo "## the rotation diagnostics (HoC cosine over 36 headings, part stability under 1 degree)"
cargo test --release -q -p placekit-laser rotation_invariant -- --nocapture 2>&1 | grep "^layer"
echo "## a library from six OTHER real Radish logs (unlabelled; never building 079)"
RADISH=()
for l in intel aces fhw orebro freiburg-101 seattle; do
    RADISH+=(--laser-log "$DATA/laser/carmen/$l-corrected.log.gz")
done
pk learn-parts "${RADISH[@]}" --long-range --max-scans 3000 --out "$L/lib-real.json"
SS=(eval --protocol single-shot --laser-log "$LOG" --labels "$LABELS" --split x:median
    --descriptor hoc --hoc-long-range --scan-stride 2)
# one 079 single-shot row; the library from the other logs unless a --parts is given
ss() {
    local lib=(--parts "$L/lib-real.json")
    [[ " $* " == *" --parts "* ]] && lib=()
    echo "$* : $(pk "${SS[@]}" "${lib[@]}" "$@" | grep -m1 overall)"
}
for layer in 0 1 2 3; do ss --hoc-layer $layer; done
echo "## the grid's best C instead of the one-standard-error rule (the default before 2026-12-24)"
for layer in 0 1 2 3; do ss --hoc-layer $layer --c-rule best; done
ss --hoc-layer 1 --hoc-align parts
ss --hoc-layer 3 --hoc-align parts
ss --hoc-layer 0 --folds-by shuffled --cv-score votes
ss --hoc-layer 1 --folds-by shuffled --cv-score votes
ss --hoc-layer 3 --folds-by shuffled --cv-score votes
for o in 2 4 8; do ss --hoc-layer 2 --hoc-orientations $o; ss --hoc-layer 3 --hoc-orientations $o; done
echo "## library sizes, folds, and C chosen on the test half (a diagnostic bound, not a result)"
for n in 4 24; do
    pk learn-parts "${RADISH[@]}" --long-range --max-scans 3000 --layers 2 --layer2-parts $n \
        --out "$L/lib-l2-$n.json"
    ss --hoc-layer 2 --parts "$L/lib-l2-$n.json"
done
for n in 20 50 500; do
    pk learn-parts "${RADISH[@]}" --long-range --max-scans 3000 --layer3-parts $n \
        --out "$L/lib-l3-$n.json"
    ss --hoc-layer 3 --parts "$L/lib-l3-$n.json"
done
for f in 2 3 8; do ss --hoc-layer 2 --folds $f; ss --hoc-layer 3 --folds $f; done
for c in 0.0001 0.0003 0.001 0.003 0.01 0.1 1 10 100; do
    for layer in 0 1 2 3; do ss --hoc-layer $layer --c-grid $c; done
done
echo "## the types pooled: one bin per region for every type of the layer (its parts' density)"
for layer in 1 2 3; do
    ss --hoc-layer $layer --hoc-types pooled
    ss --hoc-layer $layer --hoc-types pooled --c-grid 0.001
done
echo "## soft region borders (2026-12-24 evening)"
for layer in 0 1 2 3; do ss --hoc-layer $layer --hoc-borders soft; done
echo "## no [-1, 1] scaling (2026-12-24 evening): the default grid, a grid down to 1e-5, per-HoC standardisation"
for layer in 1 3; do ss --hoc-layer $layer --scale false; done
for layer in 0 1 2 3; do ss --hoc-layer $layer --scale false --c-grid 0.00001,0.0001,0.001,0.01,0.1,1,10; done
for layer in 1 3; do ss --hoc-layer $layer --scale false --standardise true; done
echo "## spatial validation inside the training half: its own median x splits it again"
# (FLASER: x is the 9th field from the end, the logger time stamp the last)
zcat "$LOG" | awk 'NR == FNR { if (FNR > 1) { split($0, f, ","); lab[f[1]] = f[2] }; next }
    $1 == "FLASER" && ($NF in lab) { print $(NF-8), $NF "," lab[$NF] }' FS=' ' "$LABELS" - \
    | sort -g > "$L/b79-x.txt"
half=$(( $(wc -l < "$L/b79-x.txt") / 2 ))
{ echo "logger_timestamp,label"; head -n "$half" "$L/b79-x.txt" | cut -d' ' -f2; } > "$L/b79-train-half.csv"
inner=$(head -n "$half" "$L/b79-x.txt" | awk '{ x[NR] = $1 } END { print x[int((NR + 1) / 2)] }')
for c in 0.0001 0.001 0.01 0.1 1 10; do
    for layer in 0 1 2 3; do
        echo "inner split x:$inner, layer $layer, C $c : $(pk eval --protocol single-shot \
            --laser-log "$LOG" --labels "$L/b79-train-half.csv" --split "x:$inner" \
            --descriptor hoc --hoc-long-range --scan-stride 2 --parts "$L/lib-real.json" \
            --hoc-layer $layer --c-grid $c | grep -m1 overall)"
    done
done
echo "## Mozos + AdaBoost: shuffled against blocked folds, and the completed feature set"
MZ=(eval --protocol single-shot --laser-log "$LOG" --labels "$LABELS" --split x:median)
for extra in "--folds-by shuffled" "" "--mozos-lines" "--mozos-fourier 200" "--mozos-lines --mozos-fourier 200"; do
    # shellcheck disable=SC2086
    echo "$extra : $(pk "${MZ[@]}" $extra | grep overall | tr '\n' ' ')"
done
echo "## Mozos features and the HoC of layers 0-3 in one linear SVM (beyond both papers)"
for layer in 0 1 2 3; do
    for rule in one-se best; do
        echo "layer $layer, --c-rule $rule : $(pk eval --protocol single-shot --laser-log "$LOG" \
            --labels "$LABELS" --split x:median --descriptor combination --combine mozos,hoc \
            --hoc-layer $layer --hoc-long-range --scan-stride 2 --parts "$L/lib-real.json" \
            --c-rule $rule | grep overall | tr '\n' ' ')"
    done
done
echo "## ... with the HoC part down-weighted (its values outnumber Mozos' 43)"
for lw in "3 0.1" "3 0.2" "3 0.4" "1 0.3"; do
    set -- $lw
    echo "layer $1, HoC weight $2 : $(pk eval --protocol single-shot --laser-log "$LOG" \
        --labels "$LABELS" --split x:median --descriptor combination --combine mozos,hoc \
        --hoc-layer $1 --hoc-long-range --scan-stride 2 --parts "$L/lib-real.json" \
        --combine-weights 1,$2 | grep overall | tr '\n' ' ')"
done
