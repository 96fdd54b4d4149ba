#!/usr/bin/env bash
# scripts/fit-point-calibration on a CSV whose rates are known by construction:
#   U_shape 0.01, d 0.3 mm: 300 points, 30 off the 2 mm shell (0.10)
#   U_shape 0.01, d 1.0 mm: 300 points, none off                (0.00)
#   U_shape 0.03, d 1.0 mm: 300 points, 150 off                 (0.50)
#   U_shape 0.03, d 0.3 mm:  50 points (under --min-count 200: takes the bin below's 0.10)
# Both axes monotone: the (0.01, 1.0) bin rises to 0.10; along U_shape alone it stays 0.00.
set -euo pipefail
src=$1 work=$2
mkdir -p "$work"
csv=$work/points.csv
{
  echo "scene,object,visible,u_shape,d_observed_mm,d_true_mm"
  for i in $(seq 1 300); do echo "0,0,1,0.01,0.3,$([ "$i" -le 30 ] && echo 3.0 || echo 0.5)"; done
  for i in $(seq 1 300); do echo "0,0,1,0.01,1.0,0.5"; done
  for i in $(seq 1 300); do echo "0,0,1,0.03,1.0,$([ "$i" -le 150 ] && echo 3.0 || echo 0.5)"; done
  for i in $(seq 1 50); do echo "0,0,1,0.03,0.3,3.0"; done
} > "$csv"
fit=$src/scripts/fit-point-calibration
row() {  # row OUTPUT K: the K-th row (0-based) of the printed initialiser, 7 values
  python3 -c 'import re,sys; t=sys.stdin.read(); v=re.findall(r"([0-9.]+)f", t.split("value = {")[1]); k=int(sys.argv[1]); print(" ".join(v[7*k:7*k+7]))' "$2" <<< "$1"
}
fail=0
expect() {  # expect WHAT GOT WANT
  if [ "$2" != "$3" ]; then echo "FAIL $1: got '$2', want '$3'"; fail=1; else echo "ok $1"; fi
}
both=$("$fit" "$csv")
u=$("$fit" "$csv" --monotone u)
expect "rows" "$(grep -c '' "$csv")" 951
expect "both, U 0-0.02" "$(row "$both" 0)" "0.100 0.100 0.100 0.100 0.100 0.100 0.100"
expect "both, U 0.02-0.05" "$(row "$both" 1)" "0.100 0.500 0.500 0.500 0.500 0.500 0.500"
expect "u, U 0-0.02" "$(row "$u" 0)" "0.100 0.000 0.000 0.000 0.000 0.000 0.000"
expect "u, U 0.02-0.05" "$(row "$u" 1)" "0.100 0.500 0.000 0.000 0.000 0.000 0.000"
grep -q "950 points" <<< "$both" || { echo "FAIL: the point count is not printed"; fail=1; }
if "$fit" "$csv" --monotone sideways > /dev/null 2>&1; then echo "FAIL: an unknown --monotone was accepted"; fail=1; fi
exit $fail
