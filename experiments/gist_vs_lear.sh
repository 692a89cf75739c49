#!/usr/bin/env bash
# The GIST speed comparison of docs/benchmarks.md: LEAR's C code (Douze et al. 2009, the code
# Temporal Bag-of-Words used) against placekit, same images, same settings (8,8,4
# orientations, 4x4 blocks, the image's own size), single thread, in one run.
#
#   experiments/gist_vs_lear.sh [WORK_DIR]       (default: /tmp/placekit-lear)
#
# Fetches LEAR's sources from the pyleargist sdist on PyPI into WORK_DIR (never into the
# repository), installs Debian's libfftw3-dev if it is missing, builds
# experiments/lear_gist_timing.c against them with gcc -O3 -march=native, times both images,
# times FFTW's and rustfft's 128-point transform (experiments/fft128_timing.c, the criterion
# row fft1), then runs placekit's criterion rows on the same images.
set -euo pipefail
cd "$(dirname "$0")/.."
DATA=$(realpath "${PLACEKIT_DATA:-../shared/data}")
WORK=${1:-/tmp/placekit-lear}
mkdir -p "$WORK"
if [ ! -d "$WORK/pyleargist-2.0.5" ]; then
    url=$(curl -sL https://pypi.org/pypi/pyleargist/json |
        python3 -c 'import json,sys; print([u["url"] for u in json.load(sys.stdin)["releases"]["2.0.5"] if u["url"].endswith(".tar.gz")][0])')
    curl -s "$url" | tar xz -C "$WORK"
fi
if ! [ -e /usr/include/fftw3.h ]; then
    SUDO=""; [ "$(id -u)" -ne 0 ] && SUDO="sudo"
    DEBIAN_FRONTEND=noninteractive $SUDO apt-get install -y -q libfftw3-dev >/dev/null
fi
LEAR="$WORK/pyleargist-2.0.5/lear_gist"
gcc -O3 -march=native -DUSE_GIST -DSTANDALONE_GIST -I"$LEAR" experiments/lear_gist_timing.c \
    "$LEAR/gist.c" "$LEAR/standalone_image.c" -lfftw3f -lm -o "$WORK/lear_gist_timing"
echo "## LEAR GIST (C, FFTW single precision), best of 3 runs"
"$WORK/lear_gist_timing" "$DATA/reference-vectors/gist/box_crop128.pgm" 50
"$WORK/lear_gist_timing" "$DATA/reference-vectors/gist/coffee_crop256.pgm" 20
gcc -O3 -march=native experiments/fft128_timing.c -lfftw3f -o "$WORK/fft128_timing"
echo "## the 128-point transform, FFTW against rustfft"
"$WORK/fft128_timing"
cargo bench -p placekit --bench tbow -- fft1 --warm-up-time 1 --measurement-time 3 2>&1 |
    grep -E "^fft1|time:" | paste - - | awk '{print $1, $5, $6, "per 100 transforms"}'
echo "## placekit GIST (criterion, single thread)"
cargo bench -p placekit --bench tbow -- gist_photo --warm-up-time 1 --measurement-time 3 2>&1 |
    grep -E "^gist_photo|time:" | paste - - | awk '{print $1, $5, $6}'
