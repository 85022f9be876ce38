#!/usr/bin/env bash
# A sanitizer preset's build and test suite with zero reports (scripts/ci/sanitize.sh and
# scripts/ci/tsan.sh): each report, a child shoal's too, is also written to
# build-PRESET/sanitizer-report.PID (the test preset's log_path), and any such file fails.
#   scripts/ci/sanitized-suite.sh PRESET
set -euo pipefail
cd "$(dirname "$0")/../.."
preset=$1
cmake --preset "$preset"
cmake --build --preset "$preset"
rm -f "build-$preset"/sanitizer-report.*
status=0
ctest --preset "$preset" || status=$?
if compgen -G "build-$preset/sanitizer-report.*" >/dev/null; then
  echo "sanitized-suite: $preset: sanitizer reports:" >&2
  cat "build-$preset"/sanitizer-report.* >&2
  status=1
fi
exit "$status"
