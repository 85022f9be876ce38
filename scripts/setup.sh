#!/usr/bin/env bash
# Installs what shoal needs on Debian bookworm, idempotently:
#   1. Debian packages (CGAL, Eigen, HDF5, GoogleTest, Google Benchmark, CLI11, toml++, ...);
#   2. Kokkos and Kokkos Kernels 3.4.1 with the OpenMP and Serial backends, built from Debian's
#      trilinos source package into a fixed prefix (Debian's binary Kokkos is Serial-only).
# Each part is skipped at once when it is already there.
#   SHOAL_DEPS   prefix root (default /opt/shoal-deps); Kokkos goes to $SHOAL_DEPS/kokkos-openmp
set -euo pipefail

deps=${SHOAL_DEPS:-/opt/shoal-deps}
kokkos_prefix=$deps/kokkos-openmp
jobs=$(nproc)
sudo=""
[[ $(id -u) -eq 0 ]] || sudo=sudo

packages=(build-essential cmake ninja-build pkg-config
  libcgal-dev libgmp-dev libmpfr-dev libboost-dev libeigen3-dev
  libhdf5-dev hdf5-tools libgtest-dev libgmock-dev libbenchmark-dev
  libcli11-dev libtomlplusplus-dev nlohmann-json3-dev)

missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi

if [[ -f $kokkos_prefix/lib/cmake/Kokkos/KokkosConfig.cmake &&
      -f $kokkos_prefix/lib/cmake/KokkosKernels/KokkosKernelsConfig.cmake ]]; then
  exit 0
fi

echo "setup: building Kokkos + Kokkos Kernels (OpenMP, Serial) into $kokkos_prefix" >&2
src=$deps/src
$sudo mkdir -p "$src"
$sudo chown "$(id -u):$(id -g)" "$deps" "$src"
if ! ls "$src"/trilinos_*.orig.tar.* >/dev/null 2>&1; then
  # Debian's source package is the only place Kokkos with OpenMP can come from here.
  if ! grep -rqs '^Types: deb-src' /etc/apt/sources.list.d/; then
    sed 's/^Types: deb$/Types: deb-src/' /etc/apt/sources.list.d/debian.sources |
      $sudo tee /etc/apt/sources.list.d/shoal-deb-src.sources >/dev/null
    $sudo apt-get update -qq
  fi
  (cd "$src" && apt-get source --download-only trilinos >/dev/null)
fi
tarball=$(ls "$src"/trilinos_*.orig.tar.* | head -1)
work=$src/trilinos
if [[ ! -d $work/kokkos || ! -d $work/kokkos-kernels ]]; then
  rm -rf "$work" && mkdir -p "$work"
  tar xf "$tarball" -C "$work" --strip-components=2 \
    --wildcards '*/packages/kokkos/*' '*/packages/kokkos-kernels/*'
fi

common=(-G Ninja -DCMAKE_BUILD_TYPE=Release -DCMAKE_CXX_STANDARD=17 -DCMAKE_CXX_EXTENSIONS=OFF
  -DCMAKE_POSITION_INDEPENDENT_CODE=ON -DBUILD_SHARED_LIBS=OFF -DCMAKE_INSTALL_PREFIX="$kokkos_prefix")
cmake -S "$work/kokkos" -B "$work/build-kokkos" "${common[@]}" \
  -DKokkos_ENABLE_SERIAL=ON -DKokkos_ENABLE_OPENMP=ON \
  -DKokkos_ENABLE_TESTS=OFF -DKokkos_ENABLE_EXAMPLES=OFF >/dev/null
cmake --build "$work/build-kokkos" -j "$jobs"
$sudo cmake --install "$work/build-kokkos" >/dev/null

# No pre-instantiation (ETI): the few files that call Kokkos Kernels compile what they use.
cmake -S "$work/kokkos-kernels" -B "$work/build-kokkos-kernels" "${common[@]}" \
  -DCMAKE_PREFIX_PATH="$kokkos_prefix" \
  -DKokkosKernels_ENABLE_TPL_BLAS=OFF -DKokkosKernels_ENABLE_TPL_LAPACK=OFF \
  -DKokkosKernels_ENABLE_TPL_CUBLAS=OFF -DKokkosKernels_ENABLE_TPL_CUSPARSE=OFF \
  -DKokkosKernels_ADD_DEFAULT_ETI=OFF -DKokkosKernels_ENABLE_TESTS=OFF \
  -DKokkosKernels_ENABLE_EXAMPLES=OFF >/dev/null
cmake --build "$work/build-kokkos-kernels" -j "$jobs"
$sudo cmake --install "$work/build-kokkos-kernels" >/dev/null
echo "setup: Kokkos installed in $kokkos_prefix" >&2
