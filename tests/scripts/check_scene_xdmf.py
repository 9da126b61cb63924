#!/usr/bin/python3
"""check_scene_xdmf.py HEMOSCALE CHECK_OUTPUT DECK OUTDIR GRIDS [CENTRE] [-- RUN_ARGS...]

Requirement (issue 14, "Scenes, output, restart"; docs/output.md, "The scene"): a run with cells
writes one XDMF, scene.xmf, whose every time is a spatial collection holding the fluid grid and
the module grids GRIDS (comma-separated, e.g. fields,cells or fields,particles,cells), each
pointing at that time's HDF5 files, and every dataset an XDMF of the run references exists with
the stated dimensions and type (tools/check_output.py). The cells must overlap the fluid in
ParaView: their vertices (um) lie inside the fluid grid's box (origin and spacing in um), and with
CENTRE (x,y,z in um, the deck's cell centre) the cells' centroid is there.

Negative controls: a scene.xmf with a misspelt dataset, a wrong dimension and a missing file is
reported by tools/check_output.py (exit 1, each named); vertices in metres instead of um fail the
overlap check.
"""
import glob
import os
import re
import shutil
import subprocess
import sys
import xml.etree.ElementTree as ET

import h5py
import numpy as np

args = sys.argv[1:]
run_args = []
if "--" in args:
    run_args = args[args.index("--") + 1:]
    args = args[: args.index("--")]
exe, check, deck, out, grids = args[:5]
centre = [float(c) for c in args[5].split(",")] if len(args) > 5 else None
want = grids.split(",")

shutil.rmtree(out, ignore_errors=True)
run = subprocess.run([exe, "run", deck, "--quiet", "--threads", "1", "--out", out] + run_args,
                     capture_output=True, text=True)
if run.returncode != 0:
    sys.exit("FAIL: the run failed:\n" + run.stdout + run.stderr)

fail = []

# 1. Every XDMF of the run against its HDF5 files.
xmfs = sorted(glob.glob(os.path.join(out, "*.xmf")))
res = subprocess.run([sys.executable, check] + xmfs, capture_output=True, text=True)
if res.returncode != 0:
    fail.append("tools/check_output.py reports problems in the run's XDMF files:\n" + res.stdout + res.stderr)

# 2. scene.xmf: one temporal collection; every time a spatial collection of the GRIDS, each
#    pointing at the HDF5 files of that step, its Time the files' time.
scene = os.path.join(out, "scene.xmf")
if not os.path.isfile(scene):
    sys.exit("FAIL: no scene.xmf in " + out + " (has " + str(os.listdir(out)) + ")")
top = ET.parse(scene).getroot().find("Domain").findall("Grid")
if len(top) != 1 or top[0].get("CollectionType") != "Temporal":
    sys.exit("FAIL: scene.xmf does not hold one temporal collection")
times = top[0].findall("Grid")
fields = sorted(glob.glob(os.path.join(out, "fields_[0-9]*.h5")))
if len(times) != len(fields) or len(times) < 2:
    fail.append("scene.xmf lists %d times, the run wrote %d field files (want >= 2)" % (len(times), len(fields)))


def inside_box(vertices_um, grid):
    """Problem ('' if none) when vertices lie outside the fluid grid's box (XDMF z y x order)."""
    dims = [int(d) for d in grid.find("Topology").get("Dimensions").split()][::-1]
    items = grid.find("Geometry").findall("DataItem")
    origin = [float(v) for v in items[0].text.split()][::-1]
    h = [float(v) for v in items[1].text.split()][::-1]
    lo = np.array(origin)
    hi = lo + np.array(h) * (np.array(dims) - 1)
    if (vertices_um.min(0) < lo).any() or (vertices_um.max(0) > hi).any():
        return "vertices span %s..%s um, the fluid grid %s..%s um" % (vertices_um.min(0), vertices_um.max(0), lo, hi)
    return ""


def overlap(vertices_um, grid):
    """Inside the fluid's box and, with CENTRE, the centroid at the deck's centre. Tolerance
    0.1 um (a fifth of a spacing): the deck's perturbation (at most 0.2 um per vertex) moves the
    centroid of 162 vertices by ~0.02 um, a few steps of flow by < 0.01 um."""
    problem = inside_box(vertices_um, grid)
    if not problem and centre is not None and np.abs(vertices_um.mean(0) - np.array(centre)).max() > 0.1:
        problem = "the cells' centroid is at %s um, the deck's centre %s um" % (vertices_um.mean(0), centre)
    return problem


checked_overlap = False
for t in times:
    if t.get("CollectionType") != "Spatial":
        fail.append("time %s is not a spatial collection" % t.get("Name"))
        continue
    step = re.search(r"_(\d{9})$", t.get("Name", ""))
    tval = float(t.find("Time").get("Value"))
    kids = {g.get("Name"): g for g in t.findall("Grid")}
    if sorted(kids) != sorted(want):
        fail.append("time %s holds grids %s, want %s" % (t.get("Name"), sorted(kids), sorted(want)))
        continue
    fluid = kids["fields"]
    if fluid.find("Topology").get("TopologyType") != "3DCoRectMesh":
        fail.append("the fields grid of %s is not a 3DCoRectMesh" % t.get("Name"))
    for name, g in kids.items():
        for item in g.iter("DataItem"):
            if item.get("Format") != "HDF":
                continue
            fname = item.text.strip().split(":")[0]
            if fname != "%s_%s.h5" % (name, step.group(1)):
                fail.append("grid %s of %s points at %s" % (name, t.get("Name"), fname))
            with h5py.File(os.path.join(out, fname), "r") as h:
                ht = h.attrs["time"] if "time" in h.attrs else h["time"][0]
            if abs(float(ht) - tval) > 1e-12 * max(abs(tval), 1e-30):
                fail.append("%s is at t = %r, its scene time %r" % (fname, float(ht), tval))
    if "cells" in kids:
        with h5py.File(os.path.join(out, "cells_%s.h5" % step.group(1)), "r") as h:
            if h["vertices"].attrs["units"] != "um":
                fail.append("cells' vertices are in %s, the fluid grid in um" % h["vertices"].attrs["units"])
            x = h["vertices"][()]
        problem = overlap(x, fluid)
        if problem:
            fail.append("%s: the cells do not overlap the fluid: %s" % (t.get("Name"), problem))
        # Negative control of the overlap check: the same vertices in metres are not where the cells are.
        if not overlap(x * 1e-6, fluid):
            fail.append("the overlap check accepts vertices in metres")
        checked_overlap = True
if "cells" in want and not checked_overlap:
    fail.append("no time with cells was checked")

# 3. Negative controls of tools/check_output.py: a broken copy of scene.xmf in the same folder.
text = open(scene).read()
broken = text.replace(":/vertices<", ":/no_such_dataset<", 1)                  # a misspelt dataset
broken = re.sub(r'Dimensions="(\d+) 3"', lambda d: 'Dimensions="%d 3"' % (int(d.group(1)) + 1), broken, count=1)
broken = re.sub(r">(\w+?)_(\d{9})\.h5:/density<", r">\1_999999999.h5:/density<", broken, count=1)  # no file
if broken.count("no_such_dataset") != 1 or "_999999999.h5" not in broken:
    fail.append("negative control: scene.xmf lacks the references to break (vertices, density)")
bad = os.path.join(out, "broken_scene.xmf")
open(bad, "w").write(broken)
res = subprocess.run([sys.executable, check, bad], capture_output=True, text=True)
os.remove(bad)
for expect in ("has no dataset /no_such_dataset", "the XDMF says (", "_999999999.h5 (for /density) does not exist"):
    if expect not in res.stdout:
        fail.append("negative control: tools/check_output.py did not report '%s':\n%s" % (expect, res.stdout))
if res.returncode == 0:
    fail.append("negative control: tools/check_output.py exits 0 on a broken XDMF")

if fail:
    print("FAIL: " + "\nFAIL: ".join(fail))
    sys.exit(1)
print("scene.xmf: %d times, each %s, every reference checked; broken references reported" % (len(times), "+".join(want)))
