# Sourced by the experiment scripts: run from the repository root, read the data from
# ../shared/data (or $PLACEKIT_DATA), write into OUT ($1, default /tmp/placekit-experiments),
# and call the release build (or $PLACEKIT_BIN) quietly through `pk`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA=$(realpath "${PLACEKIT_DATA:-../shared/data}")
OUT=${1:-/tmp/placekit-experiments}
mkdir -p "$OUT"
# PLACEKIT_BIN: a binary to run instead of this checkout's release build (e.g. a copy, so that
# a long experiment is not changed under it by a rebuild).
if [ -z "${PLACEKIT_BIN:-}" ]; then
    cargo build --release --locked -q
fi
PK_BIN=$(realpath "${PLACEKIT_BIN:-./target/release/placekit}")
pk() { "$PK_BIN" --quiet "$@"; }
VPC5=bedroom,bathroom,kitchen,living_room,dining_room

# vpc_tours VAR [PREFIX [MAKE-TOUR ARGS...]]: the six VPC homes' room timelines filled with
# rooms6/test photographs (seed = home number), written to $OUT/PREFIXhome1..6.csv; the array
# VAR gets their --sequence arguments.
vpc_tours() {
    local -n list=$1
    local prefix=${2:-}
    shift $(( $# < 2 ? $# : 2 ))
    list=()
    for h in 1 2 3 4 5 6; do
        pk make-tour --labels "$DATA/sequences/vpc-labels/Home$h/label.txt" --images "$DATA/rooms6/test" \
            --out "$OUT/${prefix}home$h.csv" --seed $h "$@"
        list+=(--sequence "$OUT/${prefix}home$h.csv")
    done
}
