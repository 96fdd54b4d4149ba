#!/usr/bin/env bash
# scripts/fit-scale-calibration on a JSON whose rates are known by construction:
#   U_scale 0.00005: 40 objects, 4 with IoU below 0.75  (0.10)
#   U_scale 0.0005:  40 objects, none below             (0.00 -> 0.10, never below the bin under it)
#   U_scale 0.005:   10 objects, all below              (under --min-count 20: the bin below's 0.10)
#   U_scale 0.05:    30 objects, 24 below               (0.80)
set -euo pipefail
src=$1 work=$2
mkdir -p "$work"
json=$work/run.json
python3 - "$json" <<'PY'
import json, sys
objs = []
def add(u, count, below):
    for k in range(count):
        objs.append({"u_scale": u, "scale_iou": 0.5 if k < below else 0.9})
add(0.00005, 40, 4); add(0.0005, 40, 0); add(0.005, 10, 10); add(0.05, 30, 24)
json.dump({"per_object": objs}, open(sys.argv[1], "w"))
PY
out=$("$src/scripts/fit-scale-calibration" "$json")
got=$(sed -n 's/^value = {\(.*\)}$/\1/p' <<< "$out")
want="0.100f, 0.100f, 0.100f, 0.100f, 0.100f, 0.800f, 0.800f, 0.800f"  # bins 0.03-0.1 and above: 0.80
fail=0
if [ "$got" != "$want" ]; then echo "FAIL values: got '$got', want '$want'"; fail=1; else echo "ok values"; fi
grep -q "^120 objects" <<< "$out" || { echo "FAIL: the object count is not printed"; fail=1; }
echo '{"per_object": [{"u_scale": 0.1}]}' > "$work/old.json"
if "$src/scripts/fit-scale-calibration" "$work/old.json" > /dev/null 2>&1; then
  echo "FAIL: a JSON without scale_iou was accepted"; fail=1
fi
exit $fail
