#!/usr/bin/env bash
# study_driver.sh HEMOSCALE STUDY_PY DECKS_DIR OUTDIR
# Requirement (issue 16, "A study driver runs a sweep ..., resumes an interrupted sweep from its
# checkpoints without redoing finished cases, and draws the paper's figures"): tools/study.py on the
# tiny study of tests/decks/study_table.json (two particle tubes, a tube with 2 packed cells, RESID
# twins of b and c; 200-300 steps each):
#  1. case a runs to the end; cases b and c are interrupted: a first pass to step 100 (--steps), and
#     the run of the whole study then skips a (done), restarts b and c from checkpoint_000000100.h5
#     (c reusing its packed cells) and ends on the state hashes (fluid, particles, cells) of
#     uninterrupted runs; status reports done/partial;
#     The RESID twin of c starts from c's packed cells (no pack stage of its own) and ends on the
#     state hashes of the twin's deck run alone, which packs them itself (same seed: same cells);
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

# Reference: cases b and c uninterrupted, and c's RESID twin packing its own cells.
for c in b c; do
  $exe run "$decks/study_$c.yaml" --quiet --state-hash --threads 1 --out "$out/ref_$c" > "$out/ref_$c.log" 2>&1
done
$exe run "$decks/study_c.yaml" --quiet --state-hash --threads 1 --out "$out/ref_c_resid" --set modules.particles.noise=false \
  > "$out/ref_c_resid.log" 2>&1
hashes() { grep -E '^state hash (fluid|particles|cells):' "$1" | sort; }
[ -n "$(hashes "$out/ref_b.log")" ] || failx "no state hash in the reference run"

# 1. a to the end, b and c to step 100, then the whole study.
S run tiny --out "$out/O" --only study_a $H
S run tiny --out "$out/O" --only study_b study_c --steps 100 --state-hash $H
S status tiny --out "$out/O" | tee "$out/status1.txt"
grep -qE '^study_a +done' "$out/status1.txt" || failx "status: study_a not done"
grep -qE '^study_b_resid +not started' "$out/status1.txt" || failx "status: study_b_resid not 'not started'"
S run tiny --out "$out/O" --state-hash $H | tee "$out/run2.txt"
grep -qE '^study_a +done \(300 steps\), skipped' "$out/run2.txt" || failx "the finished case a was not skipped"
[ "$(grep -c '^=== study.py .*hemoscale run' "$out/O/study_a/run.log")" = 1 ] || failx "case a ran twice"
for c in b c; do
  grep -qE "^study_$c +restart from step 100 " "$out/run2.txt" || failx "case $c was not restarted from step 100"
  grep -q -- "--restart $out/O/study_$c/checkpoint_000000100.h5" "$out/O/study_$c/run.log" || failx "$c's log has no --restart from checkpoint 100"
  ref=$(hashes "$out/ref_$c.log")
  got=$(awk '/^=== study.py .*--restart/{p=1} p' "$out/O/study_$c/run.log" | grep -E '^state hash (fluid|particles|cells):' | sort)
  echo "uninterrupted $c: $ref"; echo "resumed $c:       $got"
  [ "$got" = "$ref" ] || failx "the resumed case $c differs from the uninterrupted run"
  # Control: the hashes see the state (at step 100 they differ from those at the end).
  mid=$(awk '/^=== study.py .*--restart/{exit} 1' "$out/O/study_$c/run.log" | grep -E '^state hash (fluid|particles|cells):' | sort)
  [ -n "$mid" ] && [ "$mid" != "$ref" ] || failx "case $c: the hashes at step 100 equal those at the end (they would not detect a wrong state)"
done
grep -q "pack: restarting; reusing $out/O/study_c/cells_packed.h5" "$out/O/study_c/run.log" || failx "c's restart did not reuse its packed cells"
[ -f "$out/O/study_a/study_done.json" ] && [ -f "$out/O/study_b_resid/study_done.json" ] || failx "done markers missing"
# c's RESID twin: from c's packed file, no packing of its own, the bits of packing again.
grep -q -- "--set modules.cells.cells.file=$out/O/study_c/cells_packed.h5" "$out/O/study_c_resid/run.log" \
  || failx "the RESID twin of c did not start from c's packed cells"
[ ! -e "$out/O/study_c_resid/pack_cells" ] && ! grep -q "^packed 'cells'" "$out/O/study_c_resid/run.log" \
  || failx "the RESID twin of c packed its cells again"
ref=$(hashes "$out/ref_c_resid.log"); got=$(hashes "$out/O/study_c_resid/run.log")
echo "c_resid packing itself: $ref"; echo "c_resid reusing c's:    $got"
[ -n "$ref" ] && [ "$got" = "$ref" ] || failx "the RESID twin from c's packed cells differs from the twin packing its own"
[ "$ref" != "$(hashes "$out/ref_c.log")" ] || failx "control: the twin's hashes equal the thermal case's (noise off had no effect)"
S status tiny --out "$out/O" | tee "$out/status2.txt"
[ "$(grep -cE ' done ' "$out/status2.txt")" = 5 ] || failx "status: not all five cases done"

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
[ "$(wc -l < "$out/O/figures/tiny_summary.csv")" = 6 ] || failx "summary.csv: expected a header and 5 rows"
grep -q '^study_b,8,done,300,100,' "$out/O/figures/tiny_summary.csv" || failx "summary.csv: study_b row (300 steps, analysis from 100)"
grep -qE '^study_c,12,done,200,100,([^,]*,){4}[0-9.e+]+,' "$out/O/figures/tiny_summary.csv" || failx "summary.csv: study_c row without vertex updates/s"

# 3b. The tube statistics (radial_analysis's membrane/fluid keys: phi(r), shear rate(r), margination
# ratio): case c has them from its run, so O has their panels and c's row its margination ratio;
# without c (a copy holding a and b) the panels are left out; added by hand to a copy of a and b's
# results, they come back with the values put in.
for f in tiny_hematocrit.png tiny_shear_rate.png tiny_margination.png tiny_drr_over_DB.png; do
  [ -s "$out/O/figures/$f" ] || failx "figures: $f missing (case c has the tube statistics)"
done
grep -qE '^study_c,([^,]*,){15}[0-9.e+-]+,' "$out/O/figures/tiny_summary.csv" || failx "summary.csv: no margination ratio for case c"
mkdir -p "$out/N" "$out/F"
for c in study_a study_b; do cp -r "$out/O/$c" "$out/N/"; cp -r "$out/O/$c" "$out/F/"; done
S figures tiny --out "$out/N"
for f in tiny_hematocrit.png tiny_shear_rate.png tiny_margination.png; do
  [ ! -e "$out/N/figures/$f" ] || failx "figures: $f drawn without the datasets"
done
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
for f in tiny_hematocrit.png tiny_shear_rate.png tiny_margination.png; do
  [ -s "$out/F/figures/$f" ] || failx "figures with the added datasets: $f missing"
done
grep -q '^study_a,.*,1.25,0.1,' "$out/F/figures/tiny_summary.csv" || failx "summary.csv lacks the margination ratio put in"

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
