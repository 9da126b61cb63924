#!/usr/bin/env bash
# permuted_deck.sh HEMOSCALE DECK OUTDIR STEPS [all]: runs DECK with its modules (the blocks under
# `modules:`, each a line "  <name>:" and the deeper-indented lines after it) in several orders for
# STEPS steps, one thread, and requires the same state hashes (sorted: hemoscale prints them in
# deck order). Orders: the n rotations of the deck order and the n rotations of its reverse (so
# every module comes first and last, both ways round); with `all`, all n! orders. Negative
# control: the same deck with another particle seed must give other hashes (the comparison can fail).
set -euo pipefail
exe=$1 deck=$2 out=$3 steps=$4 which=${5:-rotations}
mkdir -p "$out"
rm -f "$out"/part_* "$out"/block_*
# Split: part_head (through "modules:"), block_<k> (one module each), part_tail (the next section on).
awk -v d="$out" '
  state == 0 { print > (d "/part_head"); if ($0 ~ /^modules:[ \t]*$/) state = 1; next }
  state == 1 && /^[A-Za-z]/ { state = 2 }
  state == 1 && /^  [A-Za-z_][A-Za-z0-9_]*:/ { n++ }
  state == 1 { if (n == 0) { print > (d "/part_head") } else { print > (d "/block_" n) }; next }
  { print > (d "/part_tail") }
  END { print n > (d "/count") }' "$deck"
n=$(cat "$out/count")
[ "$n" -ge 2 ] || { echo "FAIL: found $n module blocks in $deck (block-style modules: needed)"; exit 1; }
touch "$out/part_tail"

# The rotations of 1..n and of n..1, one order per line.
rotations() {
  local r k line
  for ((r = 0; r < n; r++)); do
    line=""; for ((k = 0; k < n; k++)); do line+="$(( (k + r) % n + 1 )) "; done; echo "$line"
    line=""; for ((k = 0; k < n; k++)); do line+="$(( n - (k + r) % n )) "; done; echo "$line"
  done
}

# Every permutation of 1..n (Heap's algorithm, iterative), one per line.
perms() {
  local -a a c
  local i=0 k t
  for ((k = 0; k < n; k++)); do a[k]=$((k + 1)); c[k]=0; done
  echo "${a[*]}"
  while ((i < n)); do
    if ((c[i] < i)); then
      if ((i % 2 == 0)); then k=0; else k=${c[i]}; fi
      t=${a[k]}; a[k]=${a[i]}; a[i]=$t
      echo "${a[*]}"
      c[i]=$((c[i] + 1)); i=0
    else
      c[i]=0; i=$((i + 1))
    fi
  done
}

run() { # deck file, run folder, extra args: the sorted hash lines
  OMP_NUM_THREADS=1 "$exe" run "$1" --quiet --state-hash --threads 1 --steps "$steps" --out "$2" \
    --set output.snapshots=0 --set output.series=0 --set output.checkpoints=0 "${@:3}" |
    grep '^state hash' | sort
}

first="" first_order="" count=0
while read -r order; do
  f="$out/deck_$count.yaml"
  { cat "$out/part_head"; for k in $order; do cat "$out/block_$k"; done; cat "$out/part_tail"; } > "$f"
  h=$(run "$f" "$out/run_$count")
  [ -n "$h" ] || { echo "FAIL: no state hash for order $order"; exit 1; }
  names=$(grep -E '^  [A-Za-z_][A-Za-z0-9_]*:' "$f" | sed 's/:.*//; s/^ *//' | tr '\n' ' ')
  if [ -z "$first" ]; then
    first=$h first_order=$names
    echo "order [$names]:"; echo "$h"
  elif [ "$h" != "$first" ]; then
    echo "FAIL: order [$names] gives"; echo "$h"; echo "but order [$first_order] gave"; echo "$first"; exit 1
  fi
  rm -rf "$out/run_$count"
  count=$((count + 1))
done < <(if [ "$which" = all ]; then perms; else rotations; fi)
echo "$count orders of $n modules: identical state hashes"

# Negative control: another seed of the particles changes the hashes, and the comparison sees it.
pname=$(awk '/^  [A-Za-z_][A-Za-z0-9_]*:/ { name = $1; sub(/:.*/, "", name) } /type: *brownian_ld/ { print name; exit }' "$deck")
[ -n "$pname" ] || { echo "FAIL: no brownian_ld module for the negative control"; exit 1; }
other=$(run "$deck" "$out/run_seed" --set "modules.$pname.seed=12345")
if [ "$other" = "$first" ]; then
  echo "FAIL: negative control: a different seed gave the same hashes, so the comparison cannot fail"; exit 1
fi
echo "negative control: seed 12345 of '$pname' gives other hashes (the comparison can fail)"
