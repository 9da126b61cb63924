#!/usr/bin/env bash
# bad_cli.sh HEMOSCALE DECK OUTDIR
# Requirement (issue 13): every bad command-line value is refused before anything runs: a non-zero
# exit status and a message that names the option, the bound and how to fix it. Negative control:
# the same command with a good value runs (exit 0).
set -uo pipefail
exe=$1 deck=$2 out=$3
rm -rf "$out"; mkdir -p "$out"
fail=0
refuse() { # expected text in the message, then the arguments
  local want=$1; shift
  local msg rc=0
  msg=$("$exe" "$@" 2>&1) || rc=$?
  if [ $rc -eq 0 ]; then echo "FAIL: accepted: hemoscale $*"; fail=1; return; fi
  if ! grep -qF -- "$want" <<< "$msg"; then echo "FAIL: hemoscale $*: message lacks '$want':"; echo "$msg"; fail=1; return; fi
  echo "ok (exit $rc): hemoscale $* -> $(grep -F -- "$want" <<< "$msg" | head -1)"
}
refuse "--steps: -5 is out of range: it must be at least 1" run "$deck" --steps -5 --out "$out/a"
refuse "--steps: 0 is out of range: it must be at least 1" run "$deck" --steps 0 --out "$out/a"
refuse "--steps: 'ten' is not a whole number" run "$deck" --steps ten --out "$out/a"
refuse "--steps: '1.5' is not a whole number" run "$deck" --steps 1.5 --out "$out/a"
refuse "--threads: 0 is out of range: it must be from 1 to 4096" run "$deck" --threads 0 --out "$out/a"
refuse "--threads: -2 is out of range" info "$deck" --threads -2
refuse "--threads: 'two' is not a whole number" run "$deck" --threads two --out "$out/a"
refuse "has no '='; write --set key.path=value" run "$deck" --set time.steps --out "$out/a"
refuse "has no key before '='" info "$deck" --set =3
refuse "no file '$out/none.h5'; give a checkpoint_<step>.h5" run "$deck" --restart "$out/none.h5" --out "$out/a"
refuse "is not a regular file" run "$deck" --restart "$out" --out "$out/a"
refuse "--size: 2 is out of range: it must be from 4 to 4096" bench fluid --size 2
refuse "--repeats: 0 is out of range" bench fluid --repeats 0
refuse "--particles: -1 is out of range: it must be at least 1" bench particles --particles -1
refuse "--thread-counts: 0 is out of range" bench fluid --thread-counts 0
refuse "cells '0' must be a whole number from 1 to 10000" bench membrane 0 --threads 1
refuse "evaluations 'x' must be a whole number" bench contact x --threads 1
refuse "takes no positional arguments" bench fluid 12 --single --threads 1
# Values the deck checks (the key and the value of --set), after the command line is accepted.
refuse "did you mean" run "$deck" --set time.stepz=5 --out "$out/a"
# Negative control: good values run.
"$exe" run "$deck" --steps 2 --threads 1 --set output.series=1 --quiet --out "$out/good" > "$out/good.log" 2>&1 \
  || { echo "FAIL: good values refused:"; cat "$out/good.log"; fail=1; }
[ $fail -eq 0 ] && echo "bad command-line values refused"
exit $fail
