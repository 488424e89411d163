#!/usr/bin/env bash
# One replay in a real browser (ctest label `browser`): ivpf-sim writes SCENARIO_PLANNER.html and
# its CSV, then replay_browser_test.js opens the page in headless Chromium over the DevTools pipe.
# A missing node or chromium is a failure, not a skip: scripts/install-deps --browser installs
# both (scripts/test does, so CI runs this).
#
#   run_replay_browser_test.sh IVPF_SIM SCENARIO PLANNER OUT_DIR BODIES OBSTACLES [MOVING_INDEX]
set -euo pipefail
here=$(cd "$(dirname "$0")" && pwd)
sim=$1 scenario=$2 planner=$3 out=$4 bodies=$5 obstacles=$6 moving=${7:-}
node=${IVPF_NODE:-node}
chromium=${IVPF_CHROMIUM:-/usr/bin/chromium}
if ! command -v "$node" >/dev/null; then
  echo "FAIL: '$node' not found: the browser test needs Node.js (Debian nodejs; scripts/install-deps --browser)" >&2
  exit 1
fi
if [ ! -x "$chromium" ]; then
  echo "FAIL: chromium not found at $chromium: the browser test needs Debian's chromium" \
       "(scripts/install-deps --browser), or IVPF_CHROMIUM set to one" >&2
  exit 1
fi
rm -rf "$out"
mkdir -p "$out"
"$sim" run "$scenario" --planner "$planner" --out "$out"
name=$(basename "$scenario" .yaml)_$planner
extra=()
[ -n "$moving" ] && extra=(--moving "$moving")
exec "$node" "$here/replay_browser_test.js" --html "$out/$name.html" --csv "$out/$name.csv" \
  --bodies "$bodies" --obstacles "$obstacles" --chromium "$chromium" --shots "$out" "${extra[@]}"
