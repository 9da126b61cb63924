#!/usr/bin/env bash
# compare_runs.sh HEMOSCALE DECK OUTDIR "ARGS A" "ARGS B" [extra run args...]
# Runs DECK twice with different launch arguments and requires identical state hashes (bitwise).
set -euo pipefail
exe=$1 deck=$2 out=$3 a=$4 b=$5
shift 5
ha=$($exe run "$deck" --quiet --state-hash --out "$out/a" $a "$@" | grep '^state hash')
hb=$($exe run "$deck" --quiet --state-hash --out "$out/b" $b "$@" | grep '^state hash')
echo "[$a] $ha"
echo "[$b] $hb"
[ -n "$ha" ] || { echo "no state hash printed"; exit 1; }
[ "$ha" = "$hb" ] || { echo "FAIL: states differ between '$a' and '$b'"; exit 1; }
echo "bitwise identical"
