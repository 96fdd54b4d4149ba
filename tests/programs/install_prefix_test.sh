#!/usr/bin/env bash
# The installed programs run from their prefix alone: `cmake --install` into a scratch prefix,
# then <prefix>/bin/ur5_push_loop from another folder, CLUTTEREST_MODEL unset, must use (and
# record) <prefix>/share/clutterest/models/default.clt; CLUTTEREST_MODEL and --model come first;
# <prefix>/bin/run_experiment draws its figures with <prefix>/share/clutterest/plots.
#
#   install_prefix_test.sh BUILD_DIR WORK_DIR [CMAKE]
set -euo pipefail
build=$1 work=$2 cmake=${3:-cmake}
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work/elsewhere"
prefix=$work/prefix
"$cmake" --install "$build" --prefix "$prefix" > "$work/install.log" || { cat "$work/install.log"; fail "cmake --install"; }
model=$prefix/share/clutterest/models/default.clt
for f in bin/ur5_push_loop bin/run_experiment share/clutterest/models/default.clt share/clutterest/plots/fig7.gp; do
  [[ -e $prefix/$f ]] || fail "$f not installed"
done

cd "$work/elsewhere"  # nothing relative to the source or the build tree
unset CLUTTEREST_MODEL
small=(--scene easy --num-objects 3 --max-pushes 1 --threads 1)
"$prefix/bin/ur5_push_loop" "${small[@]}" --out "$work/x" > "$work/x.log" 2>&1 || { cat "$work/x.log"; fail "installed ur5_push_loop"; }
grep -qxF "model: $model (install prefix)" "$work/x.log" || { cat "$work/x.log"; fail "it did not say it used $model"; }
grep -qF "\"model\": \"$model\"" "$work/x/summary.json" || fail "summary.json does not record $model"
grep -qF '"model_origin": "install prefix"' "$work/x/summary.json" || fail "summary.json: no model_origin"
echo "installed ur5_push_loop used $model"

# CLUTTEREST_MODEL before the prefix, --model before both (no pushes: only the lookup matters).
quick=(--scene easy --num-objects 2 --max-pushes 0 --threads 1)
used() {  # used WANT ARGS...: the run succeeds and says it used WANT
  local want=$1; shift
  "$@" > "$work/q.log" 2>&1 || { cat "$work/q.log"; fail "$*"; }
  grep -qxF "model: $want" "$work/q.log" || { cat "$work/q.log"; fail "not '$want': $*"; }
}
cp "$model" "$work/copy.clt"
used "$work/copy.clt (CLUTTEREST_MODEL)" env CLUTTEREST_MODEL="$work/copy.clt" "$prefix/bin/ur5_push_loop" "${quick[@]}" --out "$work/q"
used "$work/copy.clt (--model)" env CLUTTEREST_MODEL="$work/typo.clt" "$prefix/bin/ur5_push_loop" "${quick[@]}" \
  --model "$work/copy.clt" --out "$work/q"
if CLUTTEREST_MODEL=$work/typo.clt "$prefix/bin/ur5_push_loop" "${quick[@]}" --out "$work/q" > /dev/null 2> "$work/q.err"; then
  fail "a missing CLUTTEREST_MODEL was accepted"
fi
grep -qF "$work/typo.clt' (CLUTTEREST_MODEL) not found" "$work/q.err" || { cat "$work/q.err"; fail "no message naming CLUTTEREST_MODEL"; }
[[ $(wc -l < "$work/q.err") == 1 ]] || fail "the error is not one line"
# Without the prefix's model the source tree's is next (when it is still there).
mv "$model" "$model.away"
"$prefix/bin/ur5_push_loop" "${quick[@]}" --out "$work/q" > "$work/q.log" 2>&1 || true
grep -qE "^model: .* \(source tree\)$|no model file found \(no --model, CLUTTEREST_MODEL unset\); looked at '$model' \(install prefix\)" \
  "$work/q.log" || { cat "$work/q.log"; fail "without the prefix's model: neither the source tree's nor a message naming $model"; }
mv "$model.away" "$model"
echo "--model, CLUTTEREST_MODEL, the prefix, the source tree: in this order"

# run_experiment: the figures' scripts from the prefix.
"$prefix/bin/run_experiment" --scenes 1 --difficulty easy --num-objects 2 --total 1 --methods baseline \
  --thresholds 0.5 --estimator prism --threads 1 --no-progress --out "$work/sweep" > "$work/sweep.log" 2>&1 ||
  { cat "$work/sweep.log"; fail "installed run_experiment"; }
grep -qF "$prefix/share/clutterest/plots/fig7.gp" "$work/sweep/plots/gnuplot.sh" ||
  fail "gnuplot.sh does not use the prefix's scripts"
cmp -s "$work/sweep/results.json" /dev/null && fail "empty results.json"
echo "installed run_experiment used $prefix/share/clutterest/plots"
echo "install prefix: all checks passed"
