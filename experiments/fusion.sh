#!/usr/bin/env bash
# Camera + laser fusion on multi-modal tours (issue 27, items 1 and 3; docs/experiments.md, 5c).
#
#   experiments/fusion.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# - laser: Mozos features + AdaBoost trained on the open-door room tours of R2V plans 0-119;
# - camera: rooms6 models trained on 400 of the 500 training photographs per class (the VPC
#   system, calibrated; and the spatial-pyramid CENTRIST SVM, calibrated);
# - training tours: cross-room tours of plans 140-159 seen by a camera at 5 Hz holding each
#   photograph for a second, 20 % of the views uninformative (blurred, or a close-up filling
#   the frame), the photographs the other 100 training photographs per class: the fusion
#   weights are learned on them (eval --save-fusion);
# - test tours: plans 120-139 (the tours of section 5), photographs from rooms6/test: apartments
#   and photographs never used in training;
# - the photograph draws use three seeds: mean +- sd over them.
#
# Simulated data, tours, models and reports go to OUT_DIR/fusion (never into the repository).
# About 20 minutes on 2 cores (the transition study evaluates 72 fusions).
source "$(dirname "$0")/common.sh"
F="$OUT/fusion"
mkdir -p "$F"
PLANS="$DATA/laser/floorplans-r2v/plans"
DR4=living_room,corridor,bathroom,bedroom
SP="--descriptor pyramid-centrist --classifier svm:rbf --scale"

echo "## the laser model: open-door room tours of plans 0-119"
[ -d "$F/rooms-open" ] || pk simulate --plans "$PLANS" --limit 120 --out "$F/rooms-open" --gzip \
    --seed 1 --doors-open
[ -f "$F/laser.placekit" ] || pk train --laser-log "$F/rooms-open" --classes $DR4 --scan-stride 5 \
    --out "$F/laser.placekit" | tail -1

echo "## cross-room tours: plans 140-159 train the fusion, plans 120-139 test it"
[ -d "$F/train-tours" ] || pk simulate --plans "$PLANS" --skip 140 --limit 20 --tour cross-room \
    --visits 15 --out "$F/train-tours" --gzip --seed 6
[ -d "$F/test-tours" ] || pk simulate --plans "$PLANS" --skip 120 --limit 20 --tour cross-room \
    --visits 15 --out "$F/test-tours" --gzip --seed 5

echo "## rooms6/train split: 400 photographs per class train the camera, 100 fill the training tours"
if [ ! -d "$F/rooms6-400" ]; then
    for c in "$DATA"/rooms6/train/*/; do
        c=$(basename "$c")
        mkdir -p "$F/rooms6-400/$c" "$F/rooms6-100/$c"
        ls "$DATA/rooms6/train/$c" | sort | head -400 |
            while read -r f; do ln -s "$DATA/rooms6/train/$c/$f" "$F/rooms6-400/$c/$f"; done
        ls "$DATA/rooms6/train/$c" | sort | tail -100 |
            while read -r f; do ln -s "$DATA/rooms6/train/$c/$f" "$F/rooms6-100/$c/$f"; done
    done
fi
[ -f "$F/camera-nb.placekit" ] || pk train --data "$F/rooms6-400" --calibrate \
    --out "$F/camera-nb.placekit" | tail -1
[ -f "$F/camera-sp.placekit" ] || pk train --data "$F/rooms6-400" $SP --calibrate \
    --out "$F/camera-sp.placekit" | tail -1

# tours SET PHOTOS SEED: the camera tracks of every tour of SET, into $F/SET-SEED/; the
# arrays TOUR_ARGS get their --sequence and --laser-log arguments, in the same order.
tours() {
    local set=$1 photos=$2 seed=$3 k=0
    mkdir -p "$F/$set-$seed"
    TOUR_ARGS=()
    for f in "$F/$set"/*.txt.gz; do
        k=$((k + 1))
        local name
        name=$(basename "$f" .txt.gz)
        [ -f "$F/$set-$seed/$name.csv" ] || pk make-tour --laser-tour "$f" --images "$photos" \
            --map corridor=entrance_hall --uninformative 0.2 --seed $((seed * 100 + k)) \
            --out "$F/$set-$seed/$name.csv" >/dev/null
        TOUR_ARGS+=(--sequence "$F/$set-$seed/$name.csv" --laser-log "$f")
    done
}

# both_tours SEED: TRAIN and TEST get the training and test tours' arguments.
both_tours() {
    tours train-tours "$F/rooms6-100" "$1"
    TRAIN=("${TOUR_ARGS[@]}")
    tours test-tours "$DATA/rooms6/test" "$1"
    TEST=("${TOUR_ARGS[@]}")
}

for seed in 1 2 3; do
    both_tours $seed
    for cam in nb sp; do
        echo "### seed $seed, camera $cam: weights learned on the training tours"
        pk eval --model "$F/camera-$cam.placekit" --model "$F/laser.placekit" \
            --class-map entrance_hall=corridor "${TRAIN[@]}" \
            --save-fusion "$F/fusion-$cam-$seed.toml" --json "$F/train-$cam-$seed.json" | tail -1
        echo "### seed $seed, camera $cam: the test tours"
        pk eval --fusion "$F/fusion-$cam-$seed.toml" "${TEST[@]}" \
            --json "$F/test-$cam-$seed.json" --plot "$F/test-$cam-$seed.png"
    done
done

echo "## transitions: fixed switch rates (weights learned at each) against transitions learned"
echo "## from the training tours' labels (issue 27, item 5)"
for seed in 1 2 3; do
    both_tours $seed
    for cam in nb sp; do
        for rate in 0.025 0.05 0.1005 0.2 0.4 learned; do
            if [ $rate = learned ]; then opts=(--learn-transitions); else opts=(--switch-rate $rate); fi
            pk eval --model "$F/camera-$cam.placekit" --model "$F/laser.placekit" \
                --class-map entrance_hall=corridor "${TRAIN[@]}" "${opts[@]}" \
                --save-fusion "$F/fusion-$cam-$seed-$rate.toml" >/dev/null
            pk eval --fusion "$F/fusion-$cam-$seed-$rate.toml" "${TEST[@]}" \
                --json "$F/test-$cam-$seed-$rate.json" >/dev/null
        done
    done
done

echo "## informative-frame weighting (issue 27, item 7): each frame's evidence scaled by"
echo "## 1 - H(posterior) / ln K, the weights learned with it"
for seed in 1 2 3; do
    both_tours $seed
    for cam in nb sp; do
        for senses in camera camera,laser; do
            name=entropy-${senses/,/-}
            pk eval --model "$F/camera-$cam.placekit" --model "$F/laser.placekit" \
                --class-map entrance_hall=corridor "${TRAIN[@]}" --entropy-weighting $senses \
                --save-fusion "$F/fusion-$cam-$seed-$name.toml" >/dev/null
            pk eval --fusion "$F/fusion-$cam-$seed-$name.toml" "${TEST[@]}" \
                --json "$F/test-$cam-$seed-$name.json" >/dev/null
        done
    done
done

echo "## door-triggered resets against CUSUM and the oracle (issue 27, item 6), the laser alone"
LOGS=()
for f in "$F/test-tours"/*.txt.gz; do LOGS+=(--laser-log "$f"); done
pk eval --model "$F/laser.placekit" "${LOGS[@]}" --classes $DR4 \
    --sweep-window 1,5,10,20,50,100,inf --sweep-reset none,auto,door,oracle

echo "## mean +- sd over the seeds (mean class accuracy, %)"
python3 - "$F" <<'EOF'
import json, statistics, sys
d = sys.argv[1]
for cam in ["nb", "sp"]:
    runs = [json.load(open(f"{d}/test-{cam}-{s}.json")) for s in (1, 2, 3)]
    print(f"camera {cam}: learned weights", [r["weights"] for r in runs])
    for i, row in enumerate(runs[0]["rows"]):
        cells = []
        for key in ["per_frame", "filtered", "smoothed", "viterbi"]:
            v = [100 * r["rows"][i][key] for r in runs]
            cells.append(f"{statistics.mean(v):.2f} +- {statistics.stdev(v):.2f}")
        print(f"| {row['name']} | " + " | ".join(cells) + " |")
print("transitions and entropy weighting (test tours; camera, laser, weighted fusion: filtered / smoothed):")
for cam in ["nb", "sp"]:
    for rate in ["0.025", "0.05", "0.1005", "0.2", "0.4", "learned", "entropy-camera", "entropy-camera-laser"]:
        runs = [json.load(open(f"{d}/test-{cam}-{s}-{rate}.json")) for s in (1, 2, 3)]
        cells = []
        for i in (0, 1, 3):
            for key in ["filtered", "smoothed"]:
                v = [100 * r["rows"][i][key] for r in runs]
                cells.append(f"{statistics.mean(v):.2f} +- {statistics.stdev(v):.2f}")
        print(f"| {cam} | {rate} | " + " | ".join(cells) + " |")
EOF
