#!/usr/bin/env bash
# study_driver.sh HEMOSCALE STUDY_PY DECKS_DIR OUTDIR
# Requirement (issue 16, "A study driver runs a sweep ..., resumes an interrupted sweep from its
# checkpoints without redoing finished cases, and draws the paper's figures"): tools/study.py on the
# tiny study of tests/decks/study_table.json (two particle tubes and a RESID twin, 300 steps each):
#  1. case a runs to the end; case b is interrupted: a first pass to step 150 (--steps), and the run
#     of the whole study then skips a (done), restarts b from checkpoint_000000150.h5 and ends on the
#     state hash (fluid, particles) of an uninterrupted run of b; status reports done/partial;
#  2. SIGTERM to the driver while a case steps: exit 130, the case wrote a checkpoint, and the next
#     run resumes it from that checkpoint to a zero exit;
#  3. figures: the PNGs and the summary table exist, the table has a row per case;
#  4. negative controls: a case with a bad deck makes the driver exit non-zero naming the case and
#     its log; a folder made with other --set values is refused; an unknown study and a missing
#     hemoscale binary are refused with exit 2.
set -euo pipefail
exe=$1 study=$2 decks=$3 out=$4
rm -rf "$out"; mkdir -p "$out"
py=/usr/bin/python3
S() { $py "$study" --table "$decks/study_table.json" "$@"; }
failx() { echo "FAIL: $*"; exit 1; }
H="--hemoscale $exe --threads 1 --progress-every 2"
hashes() { grep -E '^state hash (fluid|particles):' "$1" | sort; }

# Reference: case b uninterrupted.
$exe run "$decks/study_b.yaml" --quiet --state-hash --threads 1 --out "$out/ref_b" > "$out/ref_b.log" 2>&1
ref=$(hashes "$out/ref_b.log"); [ -n "$ref" ] || failx "no state hash in the reference run"

# 1. a to the end, b to step 150, then the whole study.
S run tiny --out "$out/O" --only study_a $H
S run tiny --out "$out/O" --only study_b --steps 150 $H
S status tiny --out "$out/O" | tee "$out/status1.txt"
grep -qE '^study_a +done' "$out/status1.txt" || failx "status: study_a not done"
grep -qE '^study_b_resid +not started' "$out/status1.txt" || failx "status: study_b_resid not 'not started'"
S run tiny --out "$out/O" --state-hash $H | tee "$out/run2.txt"
grep -qE '^study_a +done \(300 steps\), skipped' "$out/run2.txt" || failx "the finished case a was not skipped"
grep -qE '^study_b +restart from step 150 ' "$out/run2.txt" || failx "case b was not restarted from step 150"
grep -q -- "--restart $out/O/study_b/checkpoint_000000150.h5" "$out/O/study_b/run.log" || failx "b's log has no --restart from checkpoint 150"
got=$(awk '/^=== study.py .*--restart/{p=1} p' "$out/O/study_b/run.log" | grep -E '^state hash (fluid|particles):' | sort)
echo "uninterrupted b: $ref"; echo "resumed b:       $got"
[ "$got" = "$ref" ] || failx "the resumed case b differs from the uninterrupted run"
[ -f "$out/O/study_a/study_done.json" ] && [ -f "$out/O/study_b_resid/study_done.json" ] || failx "done markers missing"
S status tiny --out "$out/O" | tee "$out/status2.txt"
[ "$(grep -cE ' done ' "$out/status2.txt")" = 3 ] || failx "status: not all three cases done"

# 2. SIGTERM to the driver while case a steps (a long run in another folder).
set -m
$py "$study" --table "$decks/study_table.json" run tiny --out "$out/T" --only study_a --steps 2000000 $H > "$out/term.txt" 2>&1 &
pid=$!
set +m
for _ in $(seq 1 300); do grep -q '^running ' "$out/T/study_a/run.log" 2>/dev/null && break; sleep 0.2; done
grep -q '^running ' "$out/T/study_a/run.log" || { kill -TERM $pid; failx "case a did not start stepping within 60 s"; }
sleep 1
kill -TERM $pid
rc=0; wait $pid || rc=$?
cat "$out/term.txt" | tail -3
[ $rc -eq 130 ] || failx "driver exit $rc after SIGTERM (expected 130)"
ck=$(ls "$out/T/study_a"/checkpoint_*.h5 | sort | tail -1)
[ -n "$ck" ] || failx "no checkpoint after SIGTERM"
step=$(basename "$ck" .h5 | sed 's/checkpoint_0*//')
S status tiny --out "$out/T" | grep -E "^study_a +partial +checkpoint at step $step " || failx "status: study_a not partial at step $step"
S run tiny --out "$out/T" --only study_a --steps $((step + 40)) $H | tee "$out/term2.txt"
grep -qE "^study_a +restart from step $step " "$out/term2.txt" || failx "not resumed from the SIGTERM checkpoint (step $step)"

# 3. Figures and table.
S figures tiny --out "$out/O"
for f in tiny_concentration.png tiny_drr.png tiny_bulk_drr.png tiny_summary.csv tiny_summary.md; do
  [ -s "$out/O/figures/$f" ] || failx "figures: $f missing"
done
[ "$(wc -l < "$out/O/figures/tiny_summary.csv")" = 4 ] || failx "summary.csv: expected a header and 3 rows"
grep -q '^study_b,8,done,300,150,' "$out/O/figures/tiny_summary.csv" || failx "summary.csv: study_b row (300 steps, analysis from 150)"

# 3b. The datasets of the radial analysis's cell and fluid keys (phi(r), shear rate(r), margination
# ratio; issue 16, another helper): added to copies of the results, they give their panels and columns.
cp -r "$out/O" "$out/F"; rm -rf "$out/F/figures"
$py - "$out/F" <<'PY'
import glob, sys, h5py, numpy as np
for p in glob.glob(sys.argv[1] + "/*/radial_analysis.h5"):
    with h5py.File(p, "a") as f:
        nb = len(f["r_mid"])
        f["phi_average"] = np.linspace(0.3, 0.0, nb); f["phi_average_error"] = np.full(nb, 0.01)
        f["shear_rate_average"] = np.linspace(0.0, 2000.0, nb); f["shear_rate_average_error"] = np.full(nb, 50.0)
        f.attrs["margination_ratio"] = 1.25; f.attrs["margination_ratio_error"] = 0.1
PY
S figures tiny --out "$out/F"
for f in tiny_hematocrit.png tiny_shear_rate.png tiny_margination.png tiny_drr_over_DB.png; do
  [ -s "$out/F/figures/$f" ] || failx "figures with the cell datasets: $f missing"
done
[ ! -e "$out/O/figures/tiny_hematocrit.png" ] || failx "a hematocrit panel without phi_average"
grep -q '^study_a,.*,1.25,0.1,' "$out/F/figures/tiny_summary.csv" || failx "summary.csv lacks the margination ratio"

# 4. Negative controls.
sed 's/count: 400/count: -4/' "$decks/study_a.yaml" > "$out/bad.yaml"
cat > "$out/bad_table.json" <<JSON
{"studies": {"bad": {"cases": [{"name": "good", "deck": "$decks/study_a.yaml"}, {"name": "broken", "deck": "$out/bad.yaml"}]}}}
JSON
rc=0; $py "$study" --table "$out/bad_table.json" run bad --out "$out/B" $H > "$out/bad.txt" 2>&1 || rc=$?
cat "$out/bad.txt" | tail -5
[ $rc -eq 1 ] || failx "a bad deck: exit $rc (expected 1)"
grep -q "case 'broken' failed" "$out/bad.txt" || failx "the failing case is not named"
grep -q "log: $out/B/broken/run.log" "$out/bad.txt" || failx "the failing case's log is not named"
[ -f "$out/B/good/study_done.json" ] || failx "the good case of the bad table did not run"
rc=0; S run tiny --out "$out/O" --only study_a --set time.steps=100 $H > "$out/other.txt" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "was made with another --set overrides" "$out/other.txt" || { cat "$out/other.txt"; failx "a folder of other --set values was not refused"; }
rc=0; S run nosuch --out "$out/O" $H > "$out/unknown.txt" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "unknown study 'nosuch' (known: tiny, all)" "$out/unknown.txt" || { cat "$out/unknown.txt"; failx "unknown study"; }
rc=0; S run tiny --out "$out/O" --hemoscale "$out/no_such_binary" > "$out/nobin.txt" 2>&1 || rc=$?
[ $rc -eq 2 ] && grep -q "hemoscale binary .* not found" "$out/nobin.txt" || { cat "$out/nobin.txt"; failx "missing binary"; }
echo "study driver tests passed"
