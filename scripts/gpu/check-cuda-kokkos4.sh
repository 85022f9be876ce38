#!/usr/bin/env bash
# Compile-checks the CUDA build against Kokkos 4.6 for Hopper (Kokkos_ARCH_HOPPER90, native for an
# H100) with nvcc 13 and packs its GPU bundle, on a machine without a GPU. Kept out of .ci/run for
# CI's time (see docs/install.md, "Kokkos versions and backends", for how long it takes).
#   scripts/gpu/check-cuda-kokkos4.sh [BUNDLE_DIR]   (default: a temporary folder, removed afterwards)
set -euo pipefail
cd "$(dirname "$0")/../.."
export PATH=/usr/local/cuda/bin:$PATH
command -v nvcc >/dev/null || { echo "check-cuda-kokkos4: no nvcc (/usr/local/cuda/bin or PATH)" >&2; exit 1; }

SHOAL_KOKKOS4=1 SHOAL_CUDA=1 scripts/setup.sh
cmake --preset cuda-kokkos4 && cmake --build --preset cuda-kokkos4
# Kokkos 4 links the CUDA driver's libcuda.so.1, which a machine without a GPU has not: the
# toolkit's stub lets the programs load for --version (which starts no device), and the bundle
# leaves libcuda to the GPU machine's driver as before.
stubs=$(mktemp -d)
trap 'rm -rf "$stubs"' EXIT
ln -s "$(dirname "$(command -v nvcc)")/../lib64/stubs/libcuda.so" "$stubs/libcuda.so.1"
LD_LIBRARY_PATH=$stubs build-cuda-kokkos4/shoal --version | grep -E "Kokkos 4\.6\.[0-9]+ \(.*Cuda" ||
  { echo "check-cuda-kokkos4: build-cuda-kokkos4/shoal is not a CUDA build on Kokkos 4.6" >&2; exit 1; }

bundle=${1:-}
scratch=""
if [[ -z $bundle ]]; then
  scratch=$(mktemp -d)
  bundle=$scratch/shoal-gpu
fi
# Its bundle is 62 MB, over the 60 MB that can be carried to the GPU machine with the tree
# (Kokkos 4's code is larger): this checks that it builds and starts; the bundle to carry is the
# Kokkos 3.4.1 one (.ci/run).
LD_LIBRARY_PATH=$stubs SHOAL_BUNDLE_LIMIT_MB=80 perf/gpu-bundle.sh "$bundle" build-cuda-kokkos4
SHOAL_DRIVER_PATH=$stubs "$bundle/bin/shoal" --version | grep Cuda
# Without a GPU the bundle must stop at once with exit status 3.
if "$bundle/run.sh" "$bundle/results"; then status=0; else status=$?; fi
[[ $status -eq 3 ]] || { echo "check-cuda-kokkos4: run.sh without a GPU exited $status, not 3" >&2; exit 1; }
[[ -z $scratch ]] || rm -rf "$scratch"
echo "check-cuda-kokkos4: the CUDA build against Kokkos 4.6 compiles and bundles" >&2
