#!/usr/bin/env bash
# Room segmentation on the 20 ipa_room_segmentation test maps (issue 28, item 2;
# docs/experiments.md, section 7): every method on the plain, furnished and furnished-with-
# trash-bins maps, scored against the plain maps' ground truth as Bormann et al.'s
# evaluation_segmentation.cpp scores it, one thread; then the ablation of placekit's own
# steps (ipa's pipeline alone, each step added).
#
#   experiments/segmentation.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# About 3 minutes. Pictures of three maps go to OUT_DIR/segmentation.
source "$(dirname "$0")/common.sh"
S="$OUT/segmentation"
mkdir -p "$S"
MAPS="$DATA/laser/labelled-maps-ipa/test-maps"

echo "## placekit's defaults"
pk segment-map --benchmark "$MAPS"
echo "## ipa's pipeline alone (--no-fill --merge-islands off)"
pk segment-map --benchmark "$MAPS" --no-fill --merge-islands off
echo "## the island merge's share of a border (furnished maps)"
for share in off 0.2 0.3 0.4 0.5; do
    echo "### --merge-islands $share"
    pk segment-map --benchmark "$MAPS" --variant furnished --merge-islands "$share" | tail -3
done
for m in office_e lab_ipa Freiburg79_scan; do
    pk segment-map "$MAPS/${m}_furnitures.png" --ground-truth "$MAPS/${m}_gt_segmentation.png" \
        --picture "$S/$m.png" --labels "$S/${m}_rooms.png" | tail -1
done
