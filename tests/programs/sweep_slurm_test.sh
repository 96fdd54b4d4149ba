#!/usr/bin/env bash
# scripts/sweep-slurm without Slurm: the generated array task run here for every index
# (SLURM_ARRAY_TASK_ID set), then the merge job; results.json must equal the unsharded run's byte
# for byte. A rerun task skips its finished episodes; submit.sh chains the jobs with afterok (a
# fake sbatch records the calls); bad arguments are refused.
#
#   sweep_slurm_test.sh SOURCE_DIR RUN_EXPERIMENT WORK_DIR
set -euo pipefail
src=$1 bin=$2 work=$3
fail() { echo "FAIL: $*" >&2; exit 1; }
rm -rf "$work"
mkdir -p "$work"

# A tiny sweep: 3 easy scenes of 3 objects, one push, the classical estimator (no model file).
O=(--scenes 3 --difficulty easy --num-objects 3 --total 1 --methods baseline,random --thresholds 0.3,0.5
   --estimator prism --no-progress --no-plots)
"$bin" "${O[@]}" --threads 1 --out "$work/whole" > "$work/whole.log" 2>&1 || { cat "$work/whole.log"; fail "unsharded run"; }

"$src/scripts/sweep-slurm" --shards 2 --out "$work/sharded" --partition short --time 0:10:00 --cpus 1 \
  --sbatch --account=test --bin "$bin" -- "${O[@]}" > "$work/generate.log"
jobs=$work/sharded/jobs
for f in array.sh merge.sh submit.sh; do [[ -x $jobs/$f ]] || fail "$f not written"; done
grep -qx '#SBATCH --array=0-1' "$jobs/array.sh" || fail "array.sh: no --array=0-1"
grep -qx '#SBATCH --partition=short' "$jobs/array.sh" || fail "array.sh: no partition"
grep -qx '#SBATCH --time=0:10:00' "$jobs/array.sh" || fail "array.sh: no time"
grep -qx '#SBATCH --cpus-per-task=1' "$jobs/array.sh" || fail "array.sh: no cpus"
grep -qx '#SBATCH --account=test' "$jobs/merge.sh" || fail "merge.sh: no extra option"

for i in 0 1; do
  SLURM_ARRAY_TASK_ID=$i bash "$jobs/array.sh" > "$work/task_$i.log" 2>&1 || { cat "$work/task_$i.log"; fail "task $i"; }
  grep -q "shard $i/2 done" "$work/task_$i.log" || fail "task $i: no 'shard $i/2 done'"
done
bash "$jobs/merge.sh" > "$work/merge.log" 2>&1 || { cat "$work/merge.log"; fail "merge"; }
cmp "$work/whole/results.json" "$work/sharded/results.json" || fail "results.json differs from the unsharded run"
echo "results.json identical ($(wc -c < "$work/whole/results.json") bytes)"

# Resume: task 0 again runs nothing and leaves its episode files as they were.
sums() { find "$work/sharded/episodes" -name '*.json' -printf '%p %T@ %s\n' | sort; md5sum $(find "$work/sharded/episodes" -name '*.json' | sort); }
before=$(sums)
SLURM_ARRAY_TASK_ID=0 bash "$jobs/array.sh" > "$work/rerun.log" 2>&1 || { cat "$work/rerun.log"; fail "rerun of task 0"; }
grep -q "2 episodes in this shard: 2 already done, 0 run" "$work/rerun.log" || { cat "$work/rerun.log"; fail "rerun did not skip"; }
[[ $(sums) == "$before" ]] || fail "the rerun changed episode files"
echo "rerun of task 0 skipped its 2 episodes"

# A lost episode is run again by its task, and the merge still equals the whole run.
lost=$(find "$work/sharded/episodes" -name '*.json' | sort | head -n 1)
rm "$lost"
for i in 0 1; do SLURM_ARRAY_TASK_ID=$i bash "$jobs/array.sh" > "$work/resume_$i.log" 2>&1 || fail "resume task $i"; done
grep -q "1 already done, 1 run" "$work/resume_0.log" "$work/resume_1.log" || fail "no task ran the lost episode"
[[ -f $lost ]] || fail "the lost episode was not written again"
bash "$jobs/merge.sh" > "$work/merge2.log" 2>&1 || fail "second merge"
cmp "$work/whole/results.json" "$work/sharded/results.json" || fail "results.json differs after the resume"

# No task index: a clear error, nothing run.
if (unset SLURM_ARRAY_TASK_ID; bash "$jobs/array.sh") > "$work/noindex.log" 2>&1; then fail "array.sh ran without SLURM_ARRAY_TASK_ID"; fi
grep -q "SLURM_ARRAY_TASK_ID must be the shard index" "$work/noindex.log" || fail "no message without an index"

# submit.sh: the array first, then the merge with afterok on the array's id (fake sbatch).
mkdir -p "$work/fakebin"
cat > "$work/fakebin/sbatch" <<EOF
#!/usr/bin/env bash
echo "\$*" >> "$work/sbatch.calls"
echo "4242;cluster"
EOF
chmod +x "$work/fakebin/sbatch"
PATH="$work/fakebin:$PATH" bash "$jobs/submit.sh" > "$work/submit.log"
mapfile -t calls < "$work/sbatch.calls"
[[ ${#calls[@]} == 2 ]] || fail "submit.sh called sbatch ${#calls[@]} times"
[[ ${calls[0]} == "--parsable array.sh" ]] || fail "first sbatch call: ${calls[0]}"
[[ ${calls[1]} == "--parsable --dependency=afterok:4242 merge.sh" ]] || fail "second sbatch call: ${calls[1]}"

# Bad arguments are refused with a message.
refuse() {
  local want=$1; shift
  if "$src/scripts/sweep-slurm" "$@" > "$work/refused.log" 2>&1; then fail "accepted: $*"; fi
  grep -q -- "$want" "$work/refused.log" || { cat "$work/refused.log"; fail "no '$want' for: $*"; }
}
refuse "--shards N is required" --out "$work/x" --bin "$bin"
refuse "positive integer" --shards 0 --out "$work/x" --bin "$bin"
refuse "--out DIR is required" --shards 2 --bin "$bin"
refuse "remove --shard" --shards 2 --out "$work/x" --bin "$bin" -- --shard 0/2
refuse "not among run_experiment's arguments" --shards 2 --out "$work/x" --bin "$bin" -- --out y
refuse "'confirm' is not supported" --shards 2 --out "$work/x" --bin "$bin" -- confirm --protocol p.json
refuse "not an executable" --shards 2 --out "$work/x" --bin "$work/no_such_program"
refuse "unknown option" --shards 2 --out "$work/x" --bin "$bin" --scenes 3
echo "sweep-slurm: all checks passed"
