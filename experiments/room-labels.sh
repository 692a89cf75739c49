#!/usr/bin/env bash
# A category per room of a map (issue 28, items 3-5; docs/experiments.md, section 7): the
# Freiburg 079 log's map cut into rooms, each half's rooms labelled by a Mozos + AdaBoost model
# trained on the other half (every room decision, every segmentation method, and from scans
# simulated in the map alone), scored by floor area against the rooms' majority scan labels;
# then 19 simulated R2V apartments toured cross-room (plans 120-139), each tour's map built
# from its own scans, its rooms labelled by models of 120 other apartments' rooms.
#
#   experiments/room-labels.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# About 9 minutes on 2 cores (the simulations, the per-room SVM grid and the camera SVM most of it).
source "$(dirname "$0")/common.sh"
R="$OUT/room-labels"
rm -rf "$R"
mkdir -p "$R"
LOG="$DATA/laser/carmen/freiburg-079-corrected.log.gz"
LABELS="$DATA/laser/carmen/freiburg-079-place-labels.csv"
PLANS="$DATA/laser/floorplans-r2v/plans"
DR4=living_room,corridor,bathroom,bedroom

# total JSONS...: the floor area labelled right over several `map --json` outputs.
total() {
    python3 - "$@" <<'EOF'
import json, sys
from collections import Counter
rooms = right = 0; area = area_right = 0.0; confusion = Counter()
for path in sys.argv[1:]:
    doc = json.load(open(path))
    s = doc.get("score")
    if s:
        rooms += s["rooms"]; right += s["right"]; area += s["area_m2"]; area_right += s["area_right_m2"]
    for r in doc["rooms"]:
        if "category" in r and "true_category" in r:
            confusion[(r["true_category"], r["category"])] += r["area_m2"]
print(f"{right} of {rooms} rooms, {area_right:.1f} of {area:.1f} m2: {100 * area_right / max(area, 1e-9):.1f} % of the floor area")
wrong = {f"{t} as {p}": round(a, 1) for (t, p), a in sorted(confusion.items()) if t != p}
if wrong:
    print("  taken wrongly (m2):", wrong)
EOF
}

echo "## Freiburg 079: the model of each half labels the other half's rooms"
pk train --laser-log "$LOG" --labels "$LABELS" --split x:median --part below --out "$R/b79-left.placekit"
pk train --laser-log "$LOG" --labels "$LABELS" --split x:median --part above --out "$R/b79-right.placekit"
b79() { # b79 TAG [map flags...]
    local tag=$1
    shift
    pk map --model "$R/b79-left.placekit" --laser-log "$LOG" --labels "$LABELS" --split x:median \
        --part above --json "$@" > "$R/b79-$tag-right.json"
    pk map --model "$R/b79-right.placekit" --laser-log "$LOG" --labels "$LABELS" --split x:median \
        --part below --json "$@" > "$R/b79-$tag-left.json"
    echo "### $tag: $(total "$R/b79-$tag-right.json" "$R/b79-$tag-left.json")"
}
b79 mean
b79 vote --room-decision vote
b79 product --room-decision product
b79 morphological --method morphological
b79 distance --method distance
b79 simulated --simulate
pk map --model "$R/b79-left.placekit" --laser-log "$LOG" --labels "$LABELS" --split x:median --part above \
    --picture "$R/b79-right.png" --geojson "$R/b79-right.geojson" --room-ids "$R/b79-right-ids.png" | tail -1
echo "### simulation to real: a model of simulated scans in the nine labelled maps (never building 079)"
MAPS="$DATA/laser/labelled-maps-ipa/place-labelled"
MAPARGS=()
for m in "$MAPS"/training_*.png; do MAPARGS+=(--map "$m"); done
pk simulate "${MAPARGS[@]}" --tour random-poses --scans 3000 --sensor sick-0.5 --geometry-from "$LOG" \
    --out "$R/maps-sick" --seed 4
MAPLOGS=()
for f in "$R/maps-sick"/*.txt; do MAPLOGS+=(--laser-log "$f"); done
pk train "${MAPLOGS[@]}" --classes corridor,doorway,room --scan-stride 2 --out "$R/sim2real.placekit"
pk map --model "$R/sim2real.placekit" --laser-log "$LOG" --labels "$LABELS" --json > "$R/b79-sim2real.json"
echo "### sim2real, the log's scans: $(total "$R/b79-sim2real.json")"
pk map --model "$R/sim2real.placekit" --laser-log "$LOG" --labels "$LABELS" --simulate --json \
    > "$R/b79-sim2real-simulated.json"
echo "### sim2real, simulated scans: $(total "$R/b79-sim2real-simulated.json")"
echo "### online: room changes along the right half"
pk classify --model "$R/b79-left.placekit" --laser-log "$LOG" --split x:median --part above \
    --rooms "$R/b79-right-ids.yaml" > "$R/b79-online.csv"
grep -c "entered room" "$R/b79-online.csv"

echo "## R2V: 19 apartments toured cross-room, models of 120 other apartments' rooms (doors open)"
pk simulate --plans "$PLANS" --skip 120 --limit 20 --tour cross-room --visits 15 --out "$R/tours" \
    --gzip --seed 5
pk simulate --plans "$PLANS" --limit 120 --out "$R/rooms-open" --gzip --seed 1 --doors-open
pk train --laser-log "$R/rooms-open" --classes $DR4 --scan-stride 5 --out "$R/open.placekit"
pk train --laser-log "$R/rooms-open" --classes $DR4 --per-room --classifier svm:linear \
    --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --out "$R/open-room.placekit"
r2v() { # r2v TAG MODEL [map flags...]
    local tag=$1 model=$2
    shift 2
    local out=()
    for t in "$R"/tours/*.txt.gz; do
        local j="$R/r2v-$tag-$(basename "$t" .txt.gz).json"
        pk map --model "$model" --laser-log "$t" --json "$@" > "$j"
        out+=("$j")
    done
    echo "### $tag: $(total "${out[@]}")"
}
r2v scans-mean "$R/open.placekit"
r2v scans-vote "$R/open.placekit" --room-decision vote
r2v scans-product "$R/open.placekit" --room-decision product
r2v scans-equal-priors "$R/open.placekit" --equal-priors
r2v scans-simulated "$R/open.placekit" --simulate
r2v room-summary "$R/open-room.placekit"
r2v room-summary-simulated "$R/open-room.placekit" --simulate
echo "## whole-room models of the rooms cut from 116 training tours' maps (plans 0-119)"
pk simulate --plans "$PLANS" --limit 120 --tour cross-room --visits 15 --out "$R/train-tours" \
    --gzip --seed 7
pk train --laser-log "$R/train-tours" --classes $DR4 --per-room --rooms-from-map --classifier svm:linear \
    --c-grid 0.01,0.1,1,10,100,1000 --folds 4 --out "$R/tour-room.placekit"
r2v tour-rooms "$R/tour-room.placekit"
r2v tour-rooms-simulated "$R/tour-room.placekit" --simulate

echo "## with a camera: each tour seen at 5 Hz (make-tour --laser-tour, rooms6 photographs, 20 %"
echo "## uninformative), the SP-CENTRIST SVM camera of 400 photographs per class; a camera frame's"
echo "## weight against a scan's chosen on training tours (plans 140-159, the other 100 photographs)"
if [ ! -d "$R/rooms6-400" ]; then
    for c in "$DATA"/rooms6/train/*/; do
        c=$(basename "$c")
        mkdir -p "$R/rooms6-400/$c" "$R/rooms6-100/$c"
        ls "$DATA/rooms6/train/$c" | sort | head -400 |
            while read -r f; do ln -s "$DATA/rooms6/train/$c/$f" "$R/rooms6-400/$c/$f"; done
        ls "$DATA/rooms6/train/$c" | sort | tail -n +401 |
            while read -r f; do ln -s "$DATA/rooms6/train/$c/$f" "$R/rooms6-100/$c/$f"; done
    done
fi
pk train --data "$R/rooms6-400" --descriptor pyramid-centrist --classifier svm:rbf --scale --calibrate \
    --out "$R/camera-sp.placekit"
pk simulate --plans "$PLANS" --skip 140 --limit 20 --tour cross-room --visits 15 --out "$R/train-tours-cam" \
    --gzip --seed 6
# camera_tracks TOURS PHOTOS: a camera track per tour, beside it (TOUR.csv).
camera_tracks() {
    local k=0
    for f in "$1"/*.txt.gz; do
        k=$((k + 1))
        pk make-tour --laser-tour "$f" --images "$2" --map corridor=entrance_hall --uninformative 0.2 \
            --seed $((100 + k)) --out "${f%.txt.gz}.csv" >/dev/null
    done
}
camera_tracks "$R/train-tours-cam" "$R/rooms6-100"
camera_tracks "$R/tours" "$DATA/rooms6/test"
# both TAG TOURS [map flags...]: the laser model and the camera over every tour of TOURS.
both() {
    local tag=$1 tours=$2
    shift 2
    local out=()
    for t in "$tours"/*.txt.gz; do
        local j="$R/both-$tag-$(basename "$t" .txt.gz).json"
        pk map --model "$R/open.placekit" --laser-log "$t" --camera-model "$R/camera-sp.placekit" \
            --sequence "${t%.txt.gz}.csv" --class-map entrance_hall=corridor --json "$@" > "$j"
        out+=("$j")
    done
    echo "### $tag: $(total "${out[@]}")"
}
for w in 1 3 10 15 20 30; do
    both "train-w$w" "$R/train-tours-cam" --camera-weight $w
done
for w in 1 3 10 15 20 30; do
    both "test-w$w" "$R/tours" --camera-weight $w
done
