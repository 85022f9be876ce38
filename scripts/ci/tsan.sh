#!/usr/bin/env bash
# CI's ThreadSanitizer step (.ci/run): the tsan preset (clang -fsanitize=thread over LLVM's libomp,
# which tells TSan about its barriers and locks through the archer tool) built and its suite run
# (CMakePresets.json says what it runs: the kernels at two OpenMP threads and the command line's
# runs with the Delaunay on its own std::thread beside the flow), with zero reports: each report,
# a child shoal's too, is also written to build-tsan/sanitizer-report.PID, and any such file fails.
set -euo pipefail
cd "$(dirname "$0")/../.."
[[ -f /usr/lib/llvm-14/lib/libarcher.so ]] ||
  { echo "ci-tsan: /usr/lib/llvm-14/lib/libarcher.so missing (libomp-14-dev; scripts/setup.sh)" >&2; exit 1; }

scripts/ci/sanitized-suite.sh tsan
