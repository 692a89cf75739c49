#!/usr/bin/env bash
# Regenerates the discriminative-recognition figures of docs/experiments.md (section 4):
# SVMs on spatial-pyramid CENTRIST, CRFH and GIST, the VPC pipeline with SIFT in place of
# CENTRIST, and SVM probabilities through the Bayesian filter on the VPC virtual tours.
#
#   experiments/svm.sh [OUT_DIR]      (default: /tmp/placekit-experiments)
#
# Reads ../shared/data (or $PLACEKIT_DATA), writes models, tours and JSON reports to OUT_DIR
# (never into the repository), and prints the tables. About 2 hours on 2 cores.
source "$(dirname "$0")/common.sh"
mean() { awk '/mean class/ {print $4}'; }
SP="--descriptor pyramid-centrist --classifier svm:rbf --scale"
CRFH="--descriptor crfh --classifier svm:chi2"
GIST="--descriptor gist --gist-grey --classifier svm:rbf --block-pca none --scale"

for set in scene15 rooms6; do
    echo "## $set, fixed split: mean class accuracy"
    echo "spatial-pyramid CENTRIST + RBF SVM: $(pk eval --protocol train-test --data "$DATA/$set" $SP --json "$OUT/$set-sp.json" | mean)"
    echo "CRFH (6-D) + chi2 SVM:              $(pk eval --protocol train-test --data "$DATA/$set" $CRFH --json "$OUT/$set-crfh.json" | mean)"
    echo "GIST (grey 8,8,4) + RBF SVM:        $(pk eval --protocol train-test --data "$DATA/$set" $GIST --json "$OUT/$set-gist.json" | mean)"
    echo "VPC pipeline, CENTRIST (NB):        $(pk eval --protocol train-test --data "$DATA/$set" | mean)"
    echo "VPC pipeline, SIFT (NB):            $(pk eval --protocol train-test --data "$DATA/$set" --descriptor spatial-sift | mean)"
done

echo "## SP-CENTRIST variants on the 15-scene fixed split (mean class accuracy)"
for o in "--classifier svm:rbf --standardise-input false --scale false" "--classifier svm:rbf --scale false" "--classifier svm:rbf --scale" \
         "--classifier svm:rbf --scale --c-grid 1,10,100,1000" "--classifier svm:rbf --scale --block-pca 60" \
         "--classifier svm:rbf --scale --block-pca none --standardise false --standardise-input false" \
         "--classifier svm:chi2 --block-pca none --standardise false --standardise-input false" \
         "--classifier svm:intersection --block-pca none --standardise false --standardise-input false --c-grid 0.1,1,10,100" \
         "--classifier svm:linear --scale --svm-solver cd --C 0.1 --gamma 1" \
         "--classifier svm:rbf --scale --mirror-training" "--classifier svm:rbf --scale --mirror-training --c-grid 10,100,1000" \
         "--classifier svm:rbf --scale --mirror-training --block-pca 60" "--classifier svm:rbf --scale --mirror-training --block-pca 80" \
         "--classifier svm:rbf --scale --mirror-training --pyramid-levels 4"; do
    echo "[$o] $(pk eval --protocol train-test --data "$DATA/scene15" --descriptor pyramid-centrist $o | mean)"
done

echo "## 15-scene, 5 random splits of 100 training images per class"
pk eval --protocol random-splits --data "$DATA/scene15" $SP --json "$OUT/scene15-sp-splits.json"
pk eval --protocol random-splits --data "$DATA/scene15" $CRFH --json "$OUT/scene15-crfh-splits.json"

echo "## VPC virtual tours (rooms6/test photographs on the six homes' timelines)"
vpc_tours tours
for name in centrist-nb sift-nb sp-svm crfh-svm; do
    case $name in
        centrist-nb) opts="" ;;
        sift-nb) opts="--descriptor spatial-sift" ;;
        sp-svm) opts="$SP" ;;
        crfh-svm) opts="$CRFH" ;;
    esac
    pk train --data "$DATA/rooms6" --classes $VPC5 --out "$OUT/rooms5-$name.placekit" $opts >/dev/null
    echo "### $name: per frame, then with the Bayesian filter (p_stay 0.99)"
    pk eval --model "$OUT/rooms5-$name.placekit" "${tours[@]}" --json "$OUT/tours-$name.json" | tail -4
done
echo "## cross-condition place recognition: VPR-Bench corridor, ref and query (12-frame places)"
for s in ref query; do
    (echo "path,label"; ls "$DATA/vpr/corridor/$s" | sort |
        awk -v d="$DATA/vpr/corridor/$s" '{printf "%s/%s,place%02d\n", d, $0, int((NR-1)/12)}') > "$OUT/corridor-$s.csv"
done
pairs=(--protocol sequence-pairs --sequence "$OUT/corridor-ref.csv" --sequence "$OUT/corridor-query.csv" --folds 3)
for opts in "--descriptor crfh --classifier svm:chi2" "--descriptor crfh --crfh-border 5 --classifier svm:chi2" \
            "--descriptor pyramid-centrist --classifier svm:rbf --scale" "--descriptor spatial-centrist --k 10"; do
    for p in 0.99 0.9; do
        echo "[$opts --p-stay $p] $(pk eval "${pairs[@]}" $opts --p-stay $p | tail -1)"
    done
    echo "[$opts --folds-by shuffled] $(pk eval "${pairs[@]}" $opts --folds-by shuffled | tail -1)"
done

echo "## combinations on 15-scene (fixed split): one kernel per descriptor, summed"
COMBO="--descriptor combination --combine pyramid-centrist,crfh,gist --gist-grey --classifier svm:rbf --combine-kernels rbf,chi2,rbf --svm-cache-mb 200"
echo "SP-CENTRIST + CRFH + GIST:                  $(pk eval --protocol train-test --data "$DATA/scene15" $COMBO | mean)"
echo "the same with mirrored training images:     $(pk eval --protocol train-test --data "$DATA/scene15" $COMBO --mirror-training | mean)"
GIST256="--gist-size 256 --gist-orientations 8,8,8,8"
echo "GIST 256x256, 8,8,8,8 + RBF SVM:            $(pk eval --protocol train-test --data "$DATA/scene15" $GIST $GIST256 | mean)"
echo "the mirrored combination with that GIST:    $(pk eval --protocol train-test --data "$DATA/scene15" $COMBO $GIST256 --mirror-training | mean)"
echo "CRFH with 5 border pixels + chi2 SVM:       $(pk eval --protocol train-test --data "$DATA/scene15" $CRFH --crfh-border 5 | mean)"
echo "and the combination with it too:            $(pk eval --protocol train-test --data "$DATA/scene15" $COMBO $GIST256 --crfh-border 5 --mirror-training | mean)"
echo "## SP-CENTRIST with mirrored training images: fixed split, then 5 random splits"
echo "fixed split: $(pk eval --protocol train-test --data "$DATA/scene15" $SP --mirror-training | mean)"
pk eval --protocol random-splits --data "$DATA/scene15" $SP --mirror-training
pk eval --protocol random-splits --data "$DATA/scene15" $SP --mirror-training --block-pca 60
echo "## combination weights on a validation split of the training images (70/30)"
for w in 1,1,1 2,1,1 3,1,1 4,1,1 2,0.5,1 2,1,0.5 2,1,2; do
    echo "weights $w: $(pk eval --protocol train-test --data "$DATA/scene15/train" --holdout 0.3 $COMBO --combine-weights $w | mean)"
done
echo "## the Hellinger (square-root) map of SP-CENTRIST's histograms first (--power 0.5)"
ROOT="$SP --power 0.5"
echo "15-scene fixed split:                    $(pk eval --protocol train-test --data "$DATA/scene15" $ROOT | mean)"
echo "and mirrored training images:            $(pk eval --protocol train-test --data "$DATA/scene15" $ROOT --mirror-training | mean)"
echo "rooms6 fixed split:                      $(pk eval --protocol train-test --data "$DATA/rooms6" $ROOT | mean)"
pk eval --protocol random-splits --data "$DATA/scene15" $ROOT --json "$OUT/scene15-sp-root-splits.json"
pk eval --protocol random-splits --data "$DATA/scene15" $ROOT --mirror-training --json "$OUT/scene15-sp-root-mirror-splits.json"
for p in 0.25 0.35 0.7; do
    echo "--power $p, mirrored: $(pk eval --protocol random-splits --data "$DATA/scene15" $SP --power $p --mirror-training | grep 'mean ±')"
done
pk train --data "$DATA/rooms6" --classes $VPC5 --out "$OUT/rooms5-sp-root-svm.placekit" $ROOT >/dev/null
echo "### sp-root-svm on the VPC tours: per frame, then with the Bayesian filter (p_stay 0.99)"
pk eval --model "$OUT/rooms5-sp-root-svm.placekit" "${tours[@]}" --json "$OUT/tours-sp-root-svm.json" | tail -4
for p in 0.99 0.9; do
    echo "[corridor pairs, $ROOT --p-stay $p] $(pk eval "${pairs[@]}" $ROOT --p-stay $p | tail -1)"
done
echo "[corridor pairs, $ROOT --folds-by shuffled] $(pk eval "${pairs[@]}" $ROOT --folds-by shuffled | tail -1)"
BEST="$COMBO $GIST256 --crfh-border 5 --mirror-training"
echo "the best combination, SP-CENTRIST part mapped: $(pk eval --protocol train-test --data "$DATA/scene15" $BEST --power 0.5,1,1 | mean)"
echo "and the GIST part too:                   $(pk eval --protocol train-test --data "$DATA/scene15" $BEST --power 0.5 | mean)"
echo "## combinations without mirrored training images, 15-scene then rooms6"
echo "rooms6, SP-CENTRIST + CRFH + GIST:       $(pk eval --protocol train-test --data "$DATA/rooms6" $COMBO | mean)"
for set in scene15 rooms6; do
    echo "$set, GIST 256, CRFH border 5, power 0.5: $(pk eval --protocol train-test --data "$DATA/$set" $COMBO $GIST256 --crfh-border 5 --power 0.5 | mean)"
done
echo "outputs in $OUT"
