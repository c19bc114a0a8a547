#!/usr/bin/env bash
# A tailless design study over machines with GNU parallel (ssh to each; a shared file
# system for OUT), one shard per job slot:
#
#   bash examples/explore-parallel.sh STUDY.toml OUT 8 host1,host2 [CACHE]
#
# then `tailless explore merge OUT -o study.jsonl`. Rerunning the same line resumes every
# shard where it stopped. Without a host list the shards run on this machine.
set -euo pipefail
study=${1:?usage: explore-parallel.sh STUDY OUT SHARDS [HOSTS]}
out=${2:?}
shards=${3:?}
hosts=${4:-:}
cache=${5:-$out/cache}
# shellcheck disable=SC2046 # one argument per shard number
parallel --will-cite --sshlogin "$hosts" --line-buffer \
  tailless --json explore "$study" -o "$out" --cache "$cache" --jobs 1 --shard {}/"$shards" ::: $(seq "$shards")
