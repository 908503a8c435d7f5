#!/usr/bin/env bash
# Two builds of `eom` compared on a campaign while the machine's speed
# drifts: both fly the same runs of the built-in campaign at the same time,
# one thread each, each pinned to its own core (taskset), the cores swapped
# every round, so that both see the same hour. On the project's 2-core
# virtual machine the speed of one build moved by 17-60 % between hours and
# by up to 30 % between its two cores at once (docs/notes/speed-history.md, "Stabilized
# step control"), so single rounds mean little: the ratio summed over many
# rounds is the figure, and instruction counts (callgrind) are the surer one.
#
#   bash benches/paired_campaign.sh OLD_EOM NEW_EOM [RUNS] [ROUNDS]
#
# Defaults: 150 runs, 8 rounds (about 7 s a round here). Prints each
# round's wall times and NEW/OLD, then the summed ratio. Needs 2 cores and
# taskset (util-linux).
set -euo pipefail
old=${1:?usage: paired_campaign.sh OLD_EOM NEW_EOM [RUNS] [ROUNDS]}
new=${2:?usage: paired_campaign.sh OLD_EOM NEW_EOM [RUNS] [ROUNDS]}
runs=${3:-150}
rounds=${4:-8}
work=$(mktemp -d)
trap 'rm -rf "$work"' EXIT
# wall seconds of `BIN disperse --runs RUNS` on core CORE, into FILE
fly() {
    local bin=$1 core=$2 file=$3 start end
    start=$(date +%s.%N)
    RAYON_NUM_THREADS=1 taskset -c "$core" "$bin" disperse --runs "$runs" --threads 1 \
        --out "$work/out-$core" --quiet >/dev/null
    end=$(date +%s.%N)
    echo "$end - $start" | bc >"$file"
    rm -rf "$work/out-$core"
}
total_old=0
total_new=0
for r in $(seq 1 "$rounds"); do
    if [ $((r % 2)) = 1 ]; then co=0 cn=1; else co=1 cn=0; fi
    fly "$old" "$co" "$work/old" &
    fly "$new" "$cn" "$work/new" &
    wait
    a=$(cat "$work/old")
    b=$(cat "$work/new")
    total_old=$(echo "$total_old + $a" | bc)
    total_new=$(echo "$total_new + $b" | bc)
    printf 'round %d: old %.2f s, new %.2f s, new/old %.3f\n' "$r" "$a" "$b" "$(echo "$b / $a" | bc -l)"
done
printf 'summed over %d rounds: new/old %.3f\n' "$rounds" "$(echo "$total_new / $total_old" | bc -l)"
