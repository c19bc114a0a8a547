#!/usr/bin/env bash
# A small study as a job array on a real single-node Slurm (started here by start.sh):
# the merged shards must equal the single-process run, byte for byte (records.csv holds
# every input and response, no timings).
set -euo pipefail
root=$(cd "$(dirname "$0")/../.." && pwd)
bin=${TAILLESS:-$root/target/release/tailless}
work=$(mktemp -d)
bash "$root/tests/slurm/start.sh"
export SLURM_CONF=${SLURM_DIR:-/tmp/tailless-slurm}/slurm.conf
study=$root/tests/slurm/study.toml
# The single-process run first: its cache (the polars) then serves the array's tasks.
"$bin" --json explore "$study" -o "$work/single" --cache "$work/cache" > "$work/single.json"
python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print("single run:", d["done"], "cases,", d["failed"], "failed,", round(d["wall_s"], 1), "s")' "$work/single.json"
sbatch --wait --array=1-3 --export=ALL,TAILLESS="$bin" --chdir="$work" \
  --output="$work/task-%a.out" --error="$work/task-%a.err" "$root/examples/explore-slurm.sh" "$study" "$work/sharded" "$work/cache"
for t in "$work"/task-*.out; do
  python3 -c 'import json,sys; d=json.load(open(sys.argv[1])); print(sys.argv[1].rsplit("/",1)[1], d["done"], "of", d["cases"], "cases")' "$t"
done
"$bin" explore merge "$work/sharded" -o "$work/merged.jsonl"
cmp "$work/single/records.csv" "$work/merged.csv"
echo "slurm: 3 array tasks merged equal the single run ($(($(wc -l < "$work/merged.csv") - 1)) cases)"
# The GNU parallel example, two shards on this machine, into its own directory.
PATH="$(dirname "$bin"):$PATH" bash "$root/examples/explore-parallel.sh" "$study" "$work/parallel" 2 : "$work/cache" \
  > "$work/parallel.out" 2> "$work/parallel.err"
# Shards into one directory each run the baseline, at once: in one place they took each
# other's files away mid-run (Xfoil died, optvl printed nothing) and the report lost it.
for err in "$work"/task-*.err "$work/parallel.err"; do
  if grep -H "baseline failed" "$err"; then echo "a shard's baseline failed"; exit 1; fi
done
"$bin" explore merge "$work/parallel" -o "$work/parallel.jsonl"
cmp "$work/single/records.csv" "$work/parallel.csv"
echo "GNU parallel: 2 shards merged equal the single run"
