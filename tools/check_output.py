#!/usr/bin/python3
"""Print what a hemoscale output file holds: root attributes, then every dataset with shape,
type, units and min/max. For an XDMF file (.xmf), check it against its HDF5 files instead.

    /usr/bin/python3 tools/check_output.py out/run/fields_000000100.h5 [out/run/series.h5 ...]
    /usr/bin/python3 tools/check_output.py out/run/scene.xmf [out/run/*.xmf ...]

An .xmf is checked (docs/output.md, "XDMF"): every HDF DataItem names an existing dataset of an
existing file (relative to the .xmf's folder) whose shape is the DataItem's Dimensions and whose
type fits its NumberType/Precision; a Triangle topology's NumberOfElements and a Node attribute's
rows agree with the topology and geometry; the times of a temporal collection increase. Each
problem is printed as "FAIL: ..." and the exit status is 1 if there was any.

Debian's /usr/bin/python3 has h5py (python3-h5py); other Pythons may not.
"""
import os
import sys
import xml.etree.ElementTree as ET

try:
    import h5py
    import numpy as np
except ImportError as e:  # pragma: no cover
    sys.exit(f"check_output.py: {e}; run it with /usr/bin/python3 (Debian python3-h5py)")


def text(v):
    if isinstance(v, bytes):
        v = v.decode("utf-8", "replace")
    s = str(v)
    if "\n" in s or len(s) > 60:
        first = s.splitlines()[0] if s else ""
        return f"{first[:50]!r}... ({len(s)} characters)"
    return s


def show(path):
    with h5py.File(path, "r") as f:
        print(path)
        for k in sorted(f.attrs):
            print(f"  @{k} = {text(f.attrs[k])}")

        def visit(name, obj):
            if not isinstance(obj, h5py.Dataset):
                return
            units = text(obj.attrs.get("units", ""))
            line = f"  {name:24s} {str(obj.shape):22s} {str(obj.dtype):8s} [{units}]"
            if obj.size:
                a = obj[()]
                finite = np.isfinite(a) if a.dtype.kind == "f" else np.ones(a.shape, bool)
                if finite.any():
                    line += f"  min {a[finite].min():.6g} max {a[finite].max():.6g}"
                if not finite.all():
                    line += f"  ({int((~finite).sum())} not finite)"
            print(line)

        f.visititems(visit)


# XDMF NumberType -> numpy dtype kinds it may describe ("f" float, "i" signed, "u" unsigned).
KINDS = {"Float": "f", "Int": "i", "UInt": "u", "Char": "i", "UChar": "u"}


def dims_of(item):
    return tuple(int(d) for d in item.get("Dimensions", "").split())


def check_item(item, folder, where):
    """Problems of one HDF DataItem; returns (problems, dims)."""
    dims = dims_of(item)
    ref = (item.text or "").strip()
    if ":" not in ref:
        return [f"{where}: HDF DataItem '{ref}' is not FILE:/PATH"], dims
    fname, dset = ref.split(":", 1)
    path = os.path.join(folder, fname)
    if not os.path.isfile(path):
        return [f"{where}: {fname} (for {dset}) does not exist"], dims
    with h5py.File(path, "r") as h:
        if dset not in h or not isinstance(h[dset], h5py.Dataset):
            return [f"{where}: {fname} has no dataset {dset}"], dims
        d = h[dset]
        problems = []
        if tuple(d.shape) != dims:
            problems.append(f"{where}: {fname}:{dset} is shaped {tuple(d.shape)}, the XDMF says {dims}")
        nt, prec = item.get("NumberType", "Float"), int(item.get("Precision", "4"))
        kind = KINDS.get(nt)
        if kind is None:
            problems.append(f"{where}: unknown NumberType {nt}")
        elif d.dtype.kind != kind or d.dtype.itemsize != prec:
            problems.append(f"{where}: {fname}:{dset} is {d.dtype}, the XDMF says {nt} of {prec} bytes")
        return problems, dims


def check_grid(grid, folder, where, problems):
    """A Uniform grid: its DataItems, and that topology, geometry and attributes agree."""
    name = grid.get("Name", "?")
    where = f"{where} grid {name}"
    sizes = {}
    for part in ("Topology", "Geometry"):
        node = grid.find(part)
        if node is None:
            problems.append(f"{where}: no {part}")
            continue
        for item in node.findall("DataItem"):
            if item.get("Format") == "HDF":
                p, dims = check_item(item, folder, f"{where} {part}")
                problems += p
                sizes[part] = dims
    topo = grid.find("Topology")
    ttype = topo.get("TopologyType", "") if topo is not None else ""
    points = sizes.get("Geometry", (None,))[0]
    cells = None
    if ttype in ("Triangle", "Polyvertex"):
        n = int(topo.get("NumberOfElements", "-1"))
        cells = n
        if ttype == "Triangle" and sizes.get("Topology", (None,))[0] != n:
            problems.append(f"{where}: Triangle NumberOfElements {n}, its connectivity has {sizes.get('Topology')}")
        if ttype == "Polyvertex" and points != n:
            problems.append(f"{where}: Polyvertex NumberOfElements {n}, its geometry has {points} points")
    elif ttype == "3DCoRectMesh":
        grid_dims = dims_of(topo)
    for att in grid.findall("Attribute"):
        for item in att.findall("DataItem"):
            if item.get("Format") != "HDF":
                continue
            p, dims = check_item(item, folder, f"{where} attribute {att.get('Name')}")
            problems += p
            centre = att.get("Center", "Node")
            if ttype == "3DCoRectMesh":
                if dims[:3] != grid_dims:
                    problems.append(f"{where} attribute {att.get('Name')}: {dims} on a {grid_dims} grid")
            elif centre == "Node" and points is not None and dims[:1] != (points,):
                problems.append(f"{where} attribute {att.get('Name')}: {dims[:1]} rows for {points} points")
            elif centre == "Cell" and cells is not None and dims[:1] != (cells,):
                problems.append(f"{where} attribute {att.get('Name')}: {dims[:1]} rows for {cells} cells")


def walk(grid, folder, where, problems, stats):
    gtype = grid.get("GridType", "Uniform")
    if gtype == "Collection":
        kids = grid.findall("Grid")
        if grid.get("CollectionType") == "Temporal":
            times = []
            for k in kids:
                t = k.find("Time")
                times.append(float(t.get("Value")) if t is not None else None)
            if None in times:
                problems.append(f"{where}: a time of the temporal collection {grid.get('Name')} has no Time")
            elif any(b <= a for a, b in zip(times, times[1:])):
                problems.append(f"{where}: the times of {grid.get('Name')} do not increase: {times}")
            stats["times"] = stats.get("times", 0) + len(kids)
        for k in kids:
            walk(k, folder, where, problems, stats)
    else:
        stats["grids"] = stats.get("grids", 0) + 1
        check_grid(grid, folder, where, problems)


def check_xdmf(path):
    """Problems of one XDMF file (list of strings) and a one-line summary."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        return [f"{path}: not well-formed XML: {e}"], ""
    domain = root.find("Domain")
    if domain is None:
        return [f"{path}: no Domain"], ""
    problems, stats = [], {}
    for g in domain.findall("Grid"):
        walk(g, os.path.dirname(os.path.abspath(path)), path, problems, stats)
    if not stats.get("grids"):
        problems.append(f"{path}: no grid")
    return problems, f"{path}: {stats.get('grids', 0)} grids, {stats.get('times', 0)} times"


if __name__ == "__main__":
    if len(sys.argv) < 2:
        sys.exit(__doc__)
    bad = False
    for p in sys.argv[1:]:
        if p.endswith(".xmf"):
            problems, summary = check_xdmf(p)
            for q in problems:
                print("FAIL: " + q)
            if problems:
                bad = True
            else:
                print(summary + ": every HDF reference exists with its stated dimensions and type")
        else:
            show(p)
    sys.exit(1 if bad else 0)
