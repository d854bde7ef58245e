#!/usr/bin/env bash
# Builds the fuzz targets in fuzz/ with clang's libFuzzer, AddressSanitizer and UBSan (only
# the core sources each needs; OpenCV stays uninstrumented) and runs each for SECONDS
# (default 60) from a seed corpus the script writes, keeping the corpus in out/fuzz/corpus/
# between runs. Prints per target: executions, exec/s, corpus size, coverage, and any crash
# (the crashing input is left in out/fuzz/). Needs Debian's clang (scripts/setup.sh does not
# install it: this is not part of CI, whose replay tests are tests/fuzz/).
#
#   scripts/fuzz.sh                 # every target, 60 s each
#   SECONDS_EACH=600 TARGETS=image_decode scripts/fuzz.sh
set -euo pipefail
cd "$(dirname "$0")/.."
SECONDS_EACH=${SECONDS_EACH:-60}
TARGETS=${TARGETS:-"kitti_text image_decode checkpoint train_config npy server_config request"}
OUT=${OUT:-out/fuzz}
SUPP="$PWD/fuzz/lsan.supp"  # leaks in third-party code, each explained there
CXX=${CXX:-clang++}
command -v "$CXX" > /dev/null || { echo "fuzz: $CXX not found (apt-get install clang)"; exit 2; }
mkdir -p "$OUT"
FLAGS="-std=c++17 -O1 -g -fsanitize=fuzzer,address,undefined -fno-sanitize-recover=undefined -I. -Ibuild/proto_gen $(pkg-config --cflags opencv4) -isystem /usr/include/torch/csrc/api/include"

sources() {
  case "$1" in
    kitti_text) echo "core/kitti/split.cc core/kitti/calib.cc core/kitti/poses.cc core/util/status.cc core/io/file.cc core/io/env.cc" ;;
    image_decode) echo "core/io/image.cc core/util/status.cc core/io/file.cc core/io/env.cc" ;;
    train_config) echo "trainer/train/config.cc core/model/precision.cc core/util/option_table.cc trainer/adversarial/probe_noise.cc trainer/adversarial/perturbation.cc trainer/data/samples.cc core/util/status.cc core/util/utf8.cc core/io/file.cc core/io/env.cc core/io/image.cc core/metrics/depth_errors.cc core/kitti/calib.cc core/kitti/layout.cc core/kitti/poses.cc core/kitti/split.cc" ;;
    npy) echo "core/io/npy.cc core/util/status.cc core/io/file.cc core/io/env.cc" ;;
    checkpoint) echo "core/checkpoint/checkpoint.cc core/util/json_integer.cc core/checkpoint/metadata.cc core/checkpoint/torch_save_reader.cc core/checkpoint/torch_save_writer.cc core/model/architecture.cc core/util/sha256.cc core/util/status.cc core/io/file.cc core/io/env.cc" ;;
    # Instrumented: the option table and the server's options; the rest (the probe's and the
    # estimator's validation) comes uninstrumented from the CMake build's static libraries.
    server_config) echo "server/config/server_options.cc core/util/option_table.cc core/util/utf8.cc" ;;
    # Instrumented: the request conversion, image decoding and the sweep's rules; the generated
    # protobuf code and the rest from the CMake build's static libraries.
    request) echo "server/rpc/proto_convert.cc core/io/image.cc core/metrics/robustness_sweep.cc" ;;
    *) echo "unknown target $1" >&2; exit 2 ;;
  esac
}
libs() {
  case "$1" in
    image_decode) echo "-lopencv_imgcodecs -lopencv_imgproc -lopencv_core" ;;
    kitti_text) echo "-ltorch -ltorch_cpu -lc10" ;;  # calib.h reaches core/geometry (LibTorch types)
    checkpoint) echo "-ltorch -ltorch_cpu -lc10 -lcrypto" ;;
    npy) echo "-ltorch -ltorch_cpu -lc10" ;;
    train_config) echo "-lyaml-cpp -lfmt -ltorch -ltorch_cpu -lc10 -lopencv_core -lopencv_imgproc -lopencv_imgcodecs" ;;
    server_config | request)  # needs build/ (cmake --build build --target scat_server)
      echo "-Wl,--start-group build/server/libscat_server.a build/proto/libscat_proto.a build/core/libscat_core.a -Wl,--end-group" \
        "$(pkg-config --libs grpc++ protobuf opencv4) -lprometheus-cpp-pull -lprometheus-cpp-core -lyaml-cpp -lspdlog -lfmt" \
        "-ltorch -ltorch_cpu -lc10 -lcrypto -lpthread" ;;
  esac
}

seed() {  # writes a seed corpus for target $1 into $2 (kept if it exists)
  mkdir -p "$2"
  case "$1" in
    kitti_text)
      printf '2011_09_26/2011_09_26_drive_0001_sync 3 l\n2000_01_01/2000_01_01_drive_0002_sync 17 r\n' > "$2/split.txt"
      printf '1 0 0 0 0 1 0 0 0 0 1 0\n1 0 0.001 0.01 0 1 0 0 -0.001 0 1 1.37\n' > "$2/poses.txt"
      printf 'calib_time: 09-Jan-2012 13:57:47\nS_rect_02: 1.242000e+03 3.750000e+02\nP_rect_02: 7.215377e+02 0 6.095593e+02 4.485728e+01 0 7.215377e+02 1.728540e+02 2.163791e-01 0 0 1 2.745884e-03\nR_rect_02: 1 0 0 0 1 0 0 0 1\n' > "$2/cam.txt"
      printf 'calib_time: 15-Mar-2012 11:37:16\nR: 1 0 0 0 1 0 0 0 1\nT: -4.069766e-03 -7.631618e-02 -2.717806e-01\n' > "$2/velo.txt"
      ;;
    image_decode)
      /usr/bin/python3 -c "import cv2, numpy as np; im=(np.arange(24*40*3)%251).astype(np.uint8).reshape(24,40,3); cv2.imwrite('$2/a.png', im); cv2.imwrite('$2/b.jpg', im)" 2>/dev/null ||
        printf '\x89PNG\r\n\x1a\n' > "$2/header.png"
      ;;
    train_config)  # the default config as scat-train writes it, a nested and a dotted one
      printf 'train:\n  mode: scat\n  batch_size: 4\nscat:\n  epsilon: 135\n  probe_noise: low8,gradient\ndata:\n  frame_ids: "0,-1,1,s"\n' > "$2/nested.yaml"
      printf 'model.width: 320\nmodel.height: 96\naugment.gamma: 0.3\nloss.silog_lambda: 0.85\n' > "$2/dotted.yaml"
      [ -f runs/train/config.yaml ] && cp runs/train/config.yaml "$2/run.yaml" || true
      ;;
    npy)  # numpy's own files when numpy is there, else a hand-made one
      /usr/bin/python3 -c "import numpy as np; np.save('$2/f4.npy', np.arange(12, dtype='<f4').reshape(3, 4)); np.save('$2/u2.npy', np.arange(5, dtype='<u2')); np.save('$2/i8.npy', np.arange(3))" 2>/dev/null ||
        printf '\x93NUMPY\x01\x00\x76\x00{"descr": "<f4"}' > "$2/header.npy"
      ;;
    server_config)  # the docs' example in flow style, dotted keys, and the defaults as --print-config writes them
      printf 'model:   { path: models/default.ckpt, watch_interval_seconds: 5 }\nserver:  { port: 50051, tls_cert_file: server.pem }\nprobe:   { interval_seconds: 300, corruptions: [fog, snow], severities: [1, 3, 5] }\n' > "$2/flow.yaml"
      printf 'server.port: 6000\nmetrics.port: -1\nmodel.precision: auto\nprobe.seed: 7\n' > "$2/dotted.yaml"
      build/bin/scat-serve --print-config --model m.ckpt > "$2/defaults.yaml" 2>/dev/null || true
      ;;
    request)  # the replay test's valid requests (encoded, raw RGB/BGR with padding, a stress test)
      SCAT_FUZZ_SEED_DIR="$2" build/bin/test_server_grpc --gtest_filter='RequestFuzzReplay.*' > /dev/null 2>&1 || true
      [ -n "$(ls -A "$2")" ] || printf '\x0a\x00' > "$2/empty_image.bin"
      ;;
    checkpoint)  # a real .ckpt's container and a real torch.save zip, small (see tests/fuzz/checkpoint)
      SCAT_FUZZ_SEED_DIR="$2" build/bin/test_fuzz_checkpoint > /dev/null 2>&1 || printf 'SCATCKPT' > "$2/magic.ckpt"
      ;;
  esac
}

for t in $TARGETS; do
  bin="$OUT/${t}_fuzz"
  # shellcheck disable=SC2046
  "$CXX" $FLAGS -DSCAT_VERSION='"fuzz"' "fuzz/${t}_fuzz.cc" $(sources "$t") -o "$bin" $(libs "$t")
  corpus="$OUT/corpus/$t"
  [ -d "$corpus" ] || seed "$t" "$corpus"
  log="$OUT/$t.log"
  set +e
  (cd "$OUT" && LSAN_OPTIONS="suppressions=$SUPP" "./${t}_fuzz" -max_total_time="$SECONDS_EACH" -max_len=65536 -rss_limit_mb=2048 -print_final_stats=1 \
     "corpus/$t" > "$t.log" 2>&1)
  rc=$?
  set -e
  execs=$(grep -m1 "stat::number_of_executed_units" "$log" | awk '{print $2}')
  rate=$(grep -m1 "stat::average_exec_per_sec" "$log" | awk '{print $2}')
  cov=$(grep -E "^#[0-9]+.*cov:" "$log" | tail -1 | sed -E 's/.*cov: ([0-9]+).*/\1/')
  files=$(find "$corpus" -type f | wc -l)
  verdict=$([ $rc -eq 0 ] && echo "no crash" || echo "CRASH (rc $rc, see $log and $OUT/crash-*)")
  echo "fuzz $t: ${SECONDS_EACH} s, ${execs:-?} executions, ${rate:-?} exec/s, coverage ${cov:-?} edges, corpus $files files: $verdict"
done
