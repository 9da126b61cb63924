#!/usr/bin/python3
"""check_output_doc.py HEMOSCALE DECK DOC OUTDIR

Requirement (issue 13): every file, dataset, attribute and column that docs/output.md lists in its
table "Every documented name, checked against a run" exists in the output of a real run of DECK
(fluid + particles + cells), and every dataset of the run's fields, particle and cell files is in
that table, so the page cannot drift from the code again. Negative control: the old, wrong name
`fluid_<step>.h5` must be reported missing by the same check.
"""
import csv
import glob
import os
import re
import subprocess
import sys

import h5py

exe, deck, doc, out = sys.argv[1:5]
subprocess.run(["rm", "-rf", out], check=True)
run = subprocess.run([exe, "run", deck, "--quiet", "--threads", "1", "--out", out], capture_output=True, text=True)
if run.returncode != 0:
    sys.exit("FAIL: the run failed:\n" + run.stdout + run.stderr)

# The module names of the deck stand for <particles> and <cells>.
names = {"<particles>": "particles", "<cells>": "cells"}

text = open(doc, encoding="utf-8").read()
head = "## Every documented name, checked against a run"
if head not in text:
    sys.exit("FAIL: docs/output.md lacks the section '" + head + "'")
rows = []
for line in text[text.index(head):].splitlines():
    m = re.match(r"^\|\s*`([^`]+)`\s*\|\s*(\w+)\s*\|\s*(?:`([^`]*)`)?\s*\|$", line)
    if m:
        rows.append((m.group(1), m.group(2), m.group(3) or ""))
if len(rows) < 20:
    sys.exit("FAIL: only %d rows parsed from the table" % len(rows))


def files_of(pattern):
    for k, v in names.items():
        pattern = pattern.replace(k, v)
    return sorted(glob.glob(os.path.join(out, pattern.replace("<step>", "[0-9]" * 9))))


def check(pattern, kind, name):
    """'' when the documented name exists in every file matching the pattern, else the problem."""
    files = files_of(pattern)
    if not files:
        return "no file " + pattern
    for f in files:
        if kind == "file":
            continue
        if kind == "column":
            with open(f, newline="") as fh:
                header = next(csv.reader(fh))
            cols = [h.split(" [")[0] for h in header]
            if name not in cols:
                return "%s: no column %s (has %s)" % (f, name, cols)
            continue
        with h5py.File(f, "r") as h:
            if kind == "dataset":
                if name not in h or not isinstance(h[name], h5py.Dataset):
                    return "%s: no dataset %s" % (f, name)
            elif kind == "attribute":
                obj, attr = (h[name.split("@")[0]], name.split("@")[1]) if "@" in name else (h, name)
                if attr not in obj.attrs:
                    return "%s: no attribute %s" % (f, name)
            else:
                return "unknown kind " + kind
    return ""


fail = 0
for pattern, kind, name in rows:
    problem = check(pattern, kind, name)
    if problem:
        print("FAIL: documented but missing: %s %s %s: %s" % (pattern, kind, name, problem))
        fail = 1

# The other direction: every dataset the run writes in these files is documented.
documented = {(p, n) for p, k, n in rows if k == "dataset"}
for pattern in ("fields_<step>.h5", "<particles>_<step>.h5", "<cells>_<step>.h5"):
    for f in files_of(pattern):
        with h5py.File(f, "r") as h:
            for ds in h.keys():
                if (pattern, ds) not in documented:
                    print("FAIL: written but not documented: %s dataset %s" % (pattern, ds))
                    fail = 1

# Negative control: the name the page used to give is not there, and the check says so.
if not check("fluid_<step>.h5", "file", ""):
    print("FAIL: the check accepts fluid_<step>.h5, which a run does not write")
    fail = 1

if fail:
    sys.exit(1)
print("docs/output.md: %d documented names present in the run's output; no undocumented dataset" % len(rows))
