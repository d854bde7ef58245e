#!/usr/bin/env bash
# Data-parallel training against one process, in the same run (issue "Deployment and
# scale-out", section 4): scat-train's images/s with one process and one thread, one process
# and two threads, and two ranks (--nproc 2) with one thread each, with the gradient
# all-reduce overlapped with backward() (dist.overlap, the default) and after it, alternated
# ROUNDS times (order a b c d d c b a ...) on the same TinyCity set, the same global batch and
# steps. Prints each run and the medians' ratios against one process with all THREADS threads.
#
#   bench/ddp.sh                          # ROUNDS=2 STEPS=40 SIZE=320x96 BATCH=4 MODE=baseline
#   MODE=scat SIZE=128x64 bench/ddp.sh
set -euo pipefail
cd "$(dirname "$0")/.."
BIN=${BIN:-build/bin}
ROUNDS=${ROUNDS:-2}
STEPS=${STEPS:-40}
SIZE=${SIZE:-320x96}
BATCH=${BATCH:-4}
MODE=${MODE:-baseline}
THREADS=${THREADS:-2}
W=${SIZE%x*}
H=${SIZE#*x}
WORK=${WORK:-out/bench_ddp}
mkdir -p "$WORK"
DATA="$WORK/tinycity_${W}x${H}"
if [ ! -f "$DATA/splits/train_files.txt" ]; then
  "$BIN/scat-synth" --output "$DATA" --sequences 20 --frames 12 --width "$W" --height "$H" --seed 7 --preset road \
    --no-stereo --test-fraction 0 --val-fraction 0 > /dev/null
fi

run() {  # label, launcher args, threads
  local out="$WORK/run_$1_$RANDOM"
  rm -rf "$out"
  # shellcheck disable=SC2086
  "$BIN/scat-train" $2 --data "$DATA" --output "$out" --set model.width="$W" --set model.height="$H" \
    --set train.mode="$MODE" --set train.batch_size="$BATCH" --set train.max_steps="$STEPS" --set train.epochs=1000 \
    --set train.threads="$3" --set train.num_workers=1 --set data.val_split=none --set output.plot=false \
    --set output.log_every_steps="$STEPS" --set dist.check_every_steps=0 2>&1 |
    sed -n 's/.*done at step [0-9]*: \([0-9.]*\) images\/s.*/\1/p' | tail -1
  rm -rf "$out"
}

declare -A results
labels=("1proc_1thread" "1proc_${THREADS}threads" "2ranks_1thread" "2ranks_1thread_no_overlap")
for r in $(seq "$ROUNDS"); do
  order=("${labels[@]}")
  [ $((r % 2)) = 0 ] && order=("${labels[3]}" "${labels[2]}" "${labels[1]}" "${labels[0]}")
  for l in "${order[@]}"; do
    case "$l" in
      1proc_1thread) v=$(run "$l" "" 1) ;;
      2ranks_1thread) v=$(run "$l" "--nproc 2" 1) ;;
      2ranks_1thread_no_overlap) v=$(run "$l" "--nproc 2 --set dist.overlap=false" 1) ;;
      *) v=$(run "$l" "" "$THREADS") ;;
    esac
    echo "round $r $l: $v images/s"
    results[$l]="${results[$l]:-} $v"
  done
done
median() { tr ' ' '\n' | grep -v '^$' | sort -g | awk '{a[NR]=$1} END {print (NR % 2) ? a[(NR+1)/2] : (a[NR/2] + a[NR/2+1]) / 2}'; }
base=$(echo "${results[1proc_${THREADS}threads]}" | median)
echo "mode $MODE, $SIZE, global batch $BATCH, $STEPS steps, $ROUNDS rounds (median images/s; ratio to one process with $THREADS threads):"
for l in "${labels[@]}"; do
  m=$(echo "${results[$l]}" | median)
  echo "  $l: $m images/s ($(awk -v a="$m" -v b="$base" 'BEGIN {printf "%.2fx", a / b}'))"
done
