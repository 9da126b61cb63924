#!/usr/bin/env bash
# restart.sh HEMOSCALE DECK OUTDIR "MPI LAUNCH"
# Requirement: a run continued from a checkpoint is bitwise identical to an uninterrupted one, on
# the same and on a different number of ranks (2 -> 1, 1 -> 2), from odd and even step counts; a
# truncated or corrupted checkpoint is refused with a clear message offering the previous one.
set -euo pipefail
exe=$1 deck=$2 out=$3 mpi=$4
rm -rf "$out"
hash() { grep '^state hash' | sort; }
ref=$($exe run "$deck" --quiet --state-hash --out "$out/one" --threads 1 | hash)
$mpi $exe run "$deck" --quiet --out "$out/two" --threads 1 > /dev/null
echo "uninterrupted: $ref"
check() { # name, launcher, checkpoint
  local got
  got=$($2 $exe run "$deck" --quiet --state-hash --out "$out/$1" --threads 1 --restart "$3" | hash)
  echo "$1: $got"
  [ "$got" = "$ref" ] || { echo "FAIL: $1 differs from the uninterrupted run"; exit 1; }
  # The continuation's series (series_from_<step>.csv) row by row against the uninterrupted run's,
  # to 1e-12 relative: a diagnostic that runs over the whole run (a maximum, a sum) must be in the
  # checkpoint too. Left out: the migration counters (rank_changes, owner_changes), which count
  # the moves of this run's own layout.
  /usr/bin/python3 - "$out/one/series.csv" "$out/$1"/series_from_*.csv <<'PY' || exit 1
import csv, re, sys
ref, got = list(csv.reader(open(sys.argv[1]))), list(csv.reader(open(sys.argv[2])))
if ref[0] != got[0]: sys.exit("FAIL: the continuation's series has other columns: %s" % sys.argv[2])
rows = {r[0]: r for r in ref[1:]}
skip = [i for i, c in enumerate(ref[0]) if re.search(r"\.(rank|owner)_changes ", c)]
bad = 0
if len(got) < 2: sys.exit("FAIL: the continuation's series %s has no rows" % sys.argv[2])
for r in got[1:]:
    if r[0] not in rows:
        print("FAIL: step %s of the continuation is not in the uninterrupted series" % r[0]); bad = 1; continue
    if len(r) != len(rows[r[0]]):
        print("FAIL: step %s has %d values, the uninterrupted row %d" % (r[0], len(r), len(rows[r[0]]))); bad = 1; continue
    for i, (a, b) in enumerate(zip(rows[r[0]], r)):
        if i in skip: continue
        x, y = float(a), float(b)
        if abs(x - y) > 1e-12 * max(abs(x), abs(y)) + 1e-300:
            print("FAIL: %s at step %s: %s (uninterrupted) vs %s (continued)" % (ref[0][i], r[0], a, b)); bad = 1
sys.exit(bad)
PY
}
check same_ranks_odd "" "$out/one/checkpoint_000000101.h5"
check same_ranks_even "" "$out/one/checkpoint_000000202.h5"
check two_to_one "" "$out/two/checkpoint_000000101.h5"
check one_to_two "$mpi" "$out/one/checkpoint_000000202.h5"
# Corruption: truncate the newest checkpoint; the restart must fail and offer the previous one.
cp "$out/one/checkpoint_000000303.h5" "$out/bad.h5"
truncate -s $(( $(stat -c %s "$out/one/checkpoint_000000303.h5") / 2 )) "$out/one/checkpoint_000000303.h5"
if msg=$($exe run "$deck" --quiet --out "$out/x" --restart "$out/one/checkpoint_000000303.h5" 2>&1); then
  echo "FAIL: a truncated checkpoint was accepted"; exit 1; fi
echo "truncated: $msg"
echo "$msg" | grep -q "checkpoint_000000202.h5" || { echo "FAIL: the previous checkpoint is not offered"; exit 1; }
# Corruption inside the data: flip bytes in the middle of the file copy.
printf '\xff\xff\xff\xff\xff\xff\xff\xff' | dd of="$out/bad.h5" bs=1 seek=$(( $(stat -c %s "$out/bad.h5") / 2 )) conv=notrunc status=none
if msg=$($exe run "$deck" --quiet --out "$out/x" --restart "$out/bad.h5" 2>&1); then
  echo "FAIL: a corrupted checkpoint was accepted"; exit 1; fi
echo "corrupted: $msg"
echo "$msg" | grep -qiE "corrupt|unreadable" || { echo "FAIL: no clear message"; exit 1; }
# SIGINT: a long run stops cleanly with a checkpoint and says how to continue. Job control (set -m)
# so that the background run does not start with SIGINT ignored; the signal is sent once the run
# says it is stepping ("running N steps"), not after a fixed delay that a slow set-up can outlast.
set -m
$exe run "$deck" --quiet --out "$out/sig" --threads 1 --steps 100000000 > "$out/sig.log" 2>&1 &
pid=$!
set +m
for _ in $(seq 1 600); do
  grep -q "^running " "$out/sig.log" 2>/dev/null && break
  kill -0 $pid 2>/dev/null || break
  sleep 0.2
done
grep -q "^running " "$out/sig.log" || { echo "FAIL: the run did not start stepping within 120 s"; cat "$out/sig.log"; kill -KILL $pid; exit 1; }
sleep 0.5
kill -INT $pid
rc=0; wait $pid || rc=$?
cat "$out/sig.log" | tail -3
[ $rc -eq 130 ] || { echo "FAIL: exit status $rc after SIGINT (expected 130)"; exit 1; }
grep -q "continue with: .* --restart " "$out/sig.log" || { echo "FAIL: no continuation hint"; exit 1; }
ck=$(grep -o "checkpoint [^ ;]*checkpoint_[0-9]*\.h5" "$out/sig.log" | head -1 | cut -d' ' -f2)
step=$(basename "$ck" .h5 | sed 's/checkpoint_0*//')
$exe run "$deck" --quiet --out "$out/sig" --threads 1 --restart "$ck" --steps $((step + 2)) > /dev/null \
  || { echo "FAIL: the checkpoint written at SIGINT does not restart"; exit 1; }
echo "restart tests passed"
