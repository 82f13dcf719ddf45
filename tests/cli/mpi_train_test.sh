#!/usr/bin/env bash
# mpirun -np 2 umv train / eval / report end to end: data-parallel training writes one log and
# checkpoint (rank 0); a rank killed mid-run ends the job with mpirun's message and a non-zero
# exit; the last checkpoint stays intact and --resume continues from it, single-process and
# over MPI; evaluations and reports spread over the ranks give the single-process numbers
# exactly.
# Usage: mpi_train_test.sh UMV_BINARY MPIEXEC   (from the project root)
set -uo pipefail
UMV=$1
MPIRUN=$2
MPI=("$MPIRUN" --oversubscribe --allow-run-as-root -np 2)
tmp=$(mktemp -d)
trap 'rm -rf "$tmp"' EXIT
fail() { echo "FAIL: $*"; exit 1; }

# a short run over 2 ranks: one log line per iteration, the job's env steps
"${MPI[@]}" "$UMV" train --stunt stunts/minihop.yaml --out "$tmp/run" --envs 32 --threads 1 \
  --iterations 6 --checkpoint-every 3 > "$tmp/a.log" 2>&1 || fail "2-rank training failed: $(tail -5 "$tmp/a.log")"
[[ $(wc -l < "$tmp/run/log.jsonl") -eq 6 ]] || fail "expected 6 log lines, got $(wc -l < "$tmp/run/log.jsonl")"
steps=$(tail -1 "$tmp/run/log.jsonl" | python3 -c 'import json,sys; print(json.load(sys.stdin)["env_steps"])')
[[ $steps -eq $((6 * 24 * 32 * 2)) ]] || fail "env_steps $steps, expected both ranks' $((6 * 24 * 32 * 2))"
grep -q "data-parallel over 2 MPI ranks" "$tmp/a.log" || fail "no data-parallel line"

# kill one rank mid-run
"${MPI[@]}" "$UMV" train --stunt stunts/minihop.yaml --out "$tmp/kill" --envs 32 --threads 1 \
  --iterations 100000 --checkpoint-every 2 > "$tmp/k.log" 2>&1 &
job=$!
for _ in $(seq 1 600); do
  [[ -f "$tmp/kill/checkpoint.bin" && $(wc -l < "$tmp/kill/log.jsonl" 2>/dev/null || echo 0) -ge 5 ]] && break
  sleep 0.1
done
[[ -f "$tmp/kill/checkpoint.bin" ]] || fail "no checkpoint before the kill: $(tail -5 "$tmp/k.log")"
victim=$(pgrep -f "$UMV train --stunt stunts/minihop.yaml --out $tmp/kill" | tail -1)
[[ -n $victim ]] || fail "no rank process found"
kill -9 "$victim"
wait "$job"
code=$?
[[ $code -ne 0 ]] || fail "the job exited 0 after a rank was killed"
grep -qi "exited on signal 9\|killed" "$tmp/k.log" || fail "no message about the dead rank: $(tail -8 "$tmp/k.log")"
cp "$tmp/kill/checkpoint.bin" "$tmp/saved.bin"
done_its=$(tail -1 "$tmp/kill/log.jsonl" | python3 -c 'import json,sys; print(json.load(sys.stdin)["iteration"])')

# the checkpoint is intact: resume single-process, then over MPI
"$UMV" train --resume "$tmp/kill" --iterations $((done_its + 2)) --threads 1 > "$tmp/r1.log" 2>&1 \
  || fail "single-process resume failed: $(tail -5 "$tmp/r1.log")"
"${MPI[@]}" "$UMV" train --resume "$tmp/kill" --iterations $((done_its + 4)) --threads 1 > "$tmp/r2.log" 2>&1 \
  || fail "MPI resume failed: $(tail -5 "$tmp/r2.log")"
last=$(tail -1 "$tmp/kill/log.jsonl" | python3 -c 'import json,sys; print(json.load(sys.stdin)["iteration"])')
[[ $last -eq $((done_its + 4)) ]] || fail "resumed to iteration $last, expected $((done_its + 4))"
# evaluation and report over 2 ranks: the same bytes as one process with the same seeds
P=policies/minihop/policy.bin
"$UMV" eval --policy $P --episodes 5 --seed 21 --threads 1 --json "$tmp/e1.json" > /dev/null || fail "eval"
"${MPI[@]}" "$UMV" eval --policy $P --episodes 5 --seed 21 --threads 1 --json "$tmp/e2.json" > /dev/null || fail "mpirun eval"
cmp -s "$tmp/e1.json" "$tmp/e2.json" || fail "eval over 2 ranks differs: $(diff "$tmp/e1.json" "$tmp/e2.json" | head)"
"$UMV" eval --policy $P --driving --episodes 2 --threads 1 --json "$tmp/d1.json" > /dev/null || fail "driving eval"
"${MPI[@]}" "$UMV" eval --policy $P --driving --episodes 2 --threads 1 --json "$tmp/d2.json" > /dev/null || fail "mpirun driving eval"
cmp -s "$tmp/d1.json" "$tmp/d2.json" || fail "driving eval over 2 ranks differs"
"$UMV" report --stunt stunts/minihop.yaml --policies $P --episodes 3 --threads 1 --out "$tmp/r1" > /dev/null || fail "report"
"${MPI[@]}" "$UMV" report --stunt stunts/minihop.yaml --policies $P --episodes 3 --threads 1 --out "$tmp/r2" > /dev/null || fail "mpirun report"
cmp -s "$tmp/r1/report.csv" "$tmp/r2/report.csv" || fail "report.csv over 2 ranks differs"
python3 - "$tmp/r1/report.json" "$tmp/r2/report.json" <<'PY' || fail "report.json over 2 ranks differs"
import json, sys
a, b = (json.load(open(f)) for f in sys.argv[1:])
a.pop("command"); b.pop("command")  # they differ by --out only
sys.exit(a != b)
PY

echo "mpi train: OK (killed a rank after iteration $done_its; resumed single-process and over MPI)"
