# Sourced by the experiment scripts: run from the repository root, read the data from
# ../shared/data (or $PLACEKIT_DATA), write into OUT ($1, default /tmp/placekit-experiments),
# and call the release build quietly through `pk`.
set -euo pipefail
cd "$(dirname "${BASH_SOURCE[0]}")/.."
DATA=$(realpath "${PLACEKIT_DATA:-../shared/data}")
OUT=${1:-/tmp/placekit-experiments}
mkdir -p "$OUT"
cargo build --release --locked -q
pk() { ./target/release/placekit --quiet "$@"; }
VPC5=bedroom,bathroom,kitchen,living_room,dining_room
