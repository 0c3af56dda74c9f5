#!/usr/bin/env bash
# scripts/lib/shared_data_dir.sh ROOT: prints where the recorded real data is (../shared/data,
# its README): $SONARFLEET_SHARED_DATA_DIR if set, else ROOT/../shared/data when it exists,
# else <remote.origin.url>/../shared/data when that exists (a clone of a local checkout, as
# .ci/run's), else ROOT/../shared/data. The one place scripts/ (common.sh) and CMake
# (cmake/sonarfleet.cmake) find it.
set -euo pipefail
root="${1:?usage: shared_data_dir.sh ROOT}"
if [ -n "${SONARFLEET_SHARED_DATA_DIR:-}" ]; then echo "$SONARFLEET_SHARED_DATA_DIR"; exit 0; fi
if [ ! -d "$root/../shared/data" ]; then
  origin="$(git -C "$root" config --get remote.origin.url 2>/dev/null || true)"
  origin="${origin#file://}"
  if [ -n "$origin" ] && [ -d "$origin/../shared/data" ]; then
    (cd "$origin/../shared/data" && pwd); exit 0
  fi
fi
echo "$root/../shared/data"
