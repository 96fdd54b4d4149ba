#!/usr/bin/env bash
# The main job's viewer.html in a real browser: a short ur5_push_loop run (the demo's hard scene,
# three pushes), then viewer_browser --page on the page it wrote (tests/browser/viewer_browser.cpp).
#   demo_viewer_test.sh <ur5_push_loop> <viewer_browser> <scratch-dir>
set -euo pipefail
loop=$1 browser=$2 dir=$3
rm -rf "$dir" && mkdir -p "$dir"
set +e
"$browser" --page /dev/null "$dir/probe" >/dev/null 2>&1  # 77: no Chromium (else it fails on the empty page)
rc=$?
set -e
if [ $rc -eq 77 ]; then "$browser" "$dir/probe"; exit 77; fi
"$loop" --out "$dir/demo" --max-pushes 3 > "$dir/loop.log"
tail -2 "$dir/loop.log"
grep -q "^viewer: $dir/demo/viewer.html" "$dir/loop.log"
"$browser" --page "$dir/demo/viewer.html" "$dir/browser"
