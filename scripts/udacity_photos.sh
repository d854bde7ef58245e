#!/usr/bin/env bash
# Photographs for TinyCity's photo materials (scat-synth --photo-textures): every 8th frame
# (EVERY=N: every Nth) of the four Udacity dashcam clips in ../shared/data/udacity_dashcam
# (another camera, another country: never the KITTI frames the default model is evaluated
# on), hood cut off, not undistorted (only their textures are used). About 40 frames of 1280x662; up to date runs
# return at once.
#
#   scripts/udacity_photos.sh BIN_DIR OUTPUT_DIR
set -euo pipefail
BIN=$1
DEST=$2
VIDEOS=${VIDEOS:-../shared/data/udacity_dashcam/video}
EVERY=${EVERY:-8}
[ -d "$VIDEOS" ] || { echo "no Udacity dashcam video at $VIDEOS" >&2; exit 2; }
for v in test_video project_video_cut test_small1 test_small2; do
  "$BIN/scat-video-frames" --video "$VIDEOS/$v.mp4" --intrinsics 0.5,0.9,0.5,0.5 \
    --output "$DEST/$v" --crop-bottom 0.08 --width 0 --height 0 --every "$EVERY" --min-motion 0 > /dev/null
done
