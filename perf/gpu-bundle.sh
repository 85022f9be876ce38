#!/usr/bin/env bash
# Packs the CUDA build into one self-contained folder for a bare GPU machine (x86-64 Linux with
# an NVIDIA GPU and its driver, nothing else: no compiler, no packages, no network).
#   perf/gpu-bundle.sh DIR [BUILD_DIR]     (BUILD_DIR default build-cuda: cmake --preset cuda)
# Then, on the GPU machine: DIR/run.sh [RESULTS_DIR]   (see perf/gpu-run.sh)
#
# Every shared library the programs load comes along, the C library and its loader included, so
# that nothing depends on what the GPU machine has, except the driver (libcuda), which must
# match the kernel there and is found there. Programs start through the bundled loader.
set -euo pipefail
[[ $# -ge 1 ]] || { echo "usage: perf/gpu-bundle.sh DIR [BUILD_DIR]" >&2; exit 2; }
root=$(cd "$(dirname "$0")/.." && pwd)
dir=$1
build=${2:-$root/build-cuda}
# The GPU machine takes 64 MiB with the working tree (3 MB): the bundle must stay under 60 MB to
# be carried there. SHOAL_BUNDLE_LIMIT_MB lifts that for a bundle that is only checked.
limit_mb=${SHOAL_BUNDLE_LIMIT_MB:-60}

programs=("$build/shoal" "$build/tests/shoal_kernel_tests" "$build/tests/shoal_host_tests"
          "$build/tests/shoal_cli_tests" "$build/tests/shoal_cli_analyze_tests"
          "$build/perf/shoal_bench")
for p in "${programs[@]}"; do
  [[ -x $p ]] || { echo "gpu-bundle: $p is missing: build with cmake --preset cuda first" >&2; exit 1; }
done
"${programs[0]}" --version | grep -q Cuda ||
  { echo "gpu-bundle: $build is not a CUDA build (shoal --version names no Cuda)" >&2; exit 1; }
h5diff=$(command -v h5diff) || { echo "gpu-bundle: h5diff (hdf5-tools) is needed by the CLI tests" >&2; exit 1; }
programs+=("$h5diff")

rm -rf "$dir"
mkdir -p "$dir/bin" "$dir/libexec" "$dir/lib" "$dir/data"
for p in "${programs[@]}"; do
  name=$(basename "$p")
  cp "$p" "$dir/libexec/$name"
  strip --strip-unneeded "$dir/libexec/$name"
  # A wrapper that starts the program through the bundled loader and libraries; exec keeps the
  # pid, so a test that kills the program kills it and not a shell.
  cat > "$dir/bin/$name" <<EOF
#!/bin/sh
here=\$(cd "\$(dirname "\$0")/.." && pwd)
exec "\$here/lib/ld-linux-x86-64.so.2" --library-path "\$here/lib\${SHOAL_DRIVER_PATH:+:\$SHOAL_DRIVER_PATH}" "\$here/libexec/$name" "\$@"
EOF
  chmod +x "$dir/bin/$name"
done

# The libraries, as the loader resolves them here, except the driver's own.
for p in "${programs[@]}"; do ldd "$p"; done |
  awk '/=>/ && $3 ~ /^\// {print $3} /^\t\/.*ld-linux/ {print $1}' | sort -u |
  grep -Ev '/(libcuda\.so|libnvidia-)[^/]*$' |
  while read -r lib; do
    cp -L "$lib" "$dir/lib/$(basename "$lib")"
  done
[[ -f $dir/lib/ld-linux-x86-64.so.2 ]] || { echo "gpu-bundle: no loader found by ldd" >&2; exit 1; }
strip --strip-unneeded "$dir"/lib/*.so* 2>/dev/null || true

cp "$root"/tests/data/*.json "$dir/data/"
cp "$root/perf/gpu-run.sh" "$dir/run.sh"
chmod +x "$dir/run.sh"
git -C "$root" describe --always --dirty > "$dir/VERSION" 2>/dev/null || echo unknown > "$dir/VERSION"

size_mb=$(du -sm "$dir" | cut -f1)
if ((size_mb > limit_mb)); then
  echo "gpu-bundle: $dir is $size_mb MB, over the $limit_mb MB limit" >&2
  exit 1
fi
echo "gpu-bundle: $dir ($size_mb MB): run $dir/run.sh on the GPU machine" >&2
