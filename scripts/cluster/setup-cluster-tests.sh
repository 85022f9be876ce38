#!/usr/bin/env bash
# What the sweep's cluster tests need beyond scripts/setup.sh, idempotently: Debian's OpenMPI
# (`mpirun -n 2 shoal sweep`; with libopenmpi-dev present at configure time shoal is built with
# MPI) and Slurm with munge (a single-node cluster that the test starts and stops:
# scripts/cluster/slurm-cluster.sh). Without them those tests are skipped.
set -euo pipefail
sudo=""
[[ $(id -u) -eq 0 ]] || sudo=sudo
packages=(openmpi-bin libopenmpi-dev slurm-wlm munge)
missing=()
for p in "${packages[@]}"; do
  dpkg-query -W -f='${Status}' "$p" 2>/dev/null | grep -q "ok installed" || missing+=("$p")
done
if ((${#missing[@]})); then
  echo "setup-cluster-tests: installing ${missing[*]}" >&2
  $sudo apt-get update -qq
  DEBIAN_FRONTEND=noninteractive $sudo apt-get install -y -qq --no-install-recommends "${missing[@]}"
fi
