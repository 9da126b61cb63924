#!/usr/bin/env python3
"""Per-step cost of a cell-laden tube against the rank count, for the design of issue 15
(docs/architecture.md, "Cells over ranks"): 1D slabs along the flow axis, each cell held by its
owner and by every rank within its reach (ghosts integrated redundantly, vertex force sums exchanged
for the shared cells).

    /usr/bin/python3 tools/rank_model.py                       # the 1 mm x 20 um vessel at 20 %
    /usr/bin/python3 tools/rank_model.py --length-um 30 --ranks 1 2   # the paper's tube

The per-node and per-vertex costs are measured, not assumed: the defaults are one thread of
`hemoscale bench cells hct20 613 K --threads 1 --steps 30 --repeats 1` on 2026-12-17 (fluid alone
1.66 ms for 75 400 nodes: 22 ns per node; of the coupled step beyond the fluid, the membrane's
forces and integration, 4.3 ms for 12 260 vertices (0.35 us per vertex), are repeated by every
holder of a cell, while the link search, the links' bounce-back, the gather and the contact, 60.6 ms
at K = 1 and 21.4 ms at K = 10 (4.9 and 1.75 us per vertex), split with the slabs: a holder does
them for the links and pairs on its own slab only). The network figures are assumptions
(options): a cluster's 10 GB/s and 2 us per message. This is a model: it shows where a 1D split
stops (slabs thinner than the reach) and what the halo costs, not a measurement of scaling.
"""
import argparse
import math


def model(a, ranks):
    area = math.pi * (0.5 * a.diameter_um) ** 2          # um^2, the lumen
    nodes = area * a.length_um / a.dx_um ** 3              # fluid nodes, about
    vcell = 93.3                                           # um^3, the paper's 613-vertex cell
    cells = a.hematocrit * area * a.length_um / vcell
    w = a.length_um / ranks                                # slab width, um
    refused = ranks > 1 and w < a.reach_um
    line = cells / a.length_um                             # cells per um of vessel
    owned = cells / ranks
    # ghosts: cells whose centroid lies within reach of one of the two faces, on the other side
    ghosts = 0.0 if ranks == 1 else min(cells - owned, 2.0 * line * min(a.reach_um, w))
    held = owned + ghosts
    t_fluid = nodes / ranks * a.ns_per_node * 1e-9
    t_cells = (held * a.us_per_vertex_held + cells / ranks * a.us_per_vertex_split) * a.vertices * 1e-6
    plane = area / a.dx_um ** 2                            # nodes of one x-plane
    bytes_fluid = 0 if ranks == 1 else 2 * 5 * plane * 8   # both faces, 5 populations of one plane
    bytes_cells = 0 if ranks == 1 else ghosts * a.vertices * 9 * 8
    msgs = 0 if ranks == 1 else 4                          # fluid and cells, to each neighbour
    t_comm = msgs * a.latency_us * 1e-6 + (bytes_fluid + bytes_cells) / (a.bandwidth_gbs * 1e9)
    return {"ranks": ranks, "w": w, "refused": refused, "nodes": nodes / ranks, "owned": owned,
            "ghosts": ghosts, "t_fluid": t_fluid, "t_cells": t_cells, "t_comm": t_comm,
            "bytes": bytes_fluid + bytes_cells, "total": t_fluid + t_cells + t_comm, "cells": cells}


def main():
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    p.add_argument("--length-um", type=float, default=1000.0)
    p.add_argument("--diameter-um", type=float, default=20.0)
    p.add_argument("--dx-um", type=float, default=0.5)
    p.add_argument("--hematocrit", type=float, default=0.2)
    p.add_argument("--vertices", type=int, default=613)
    p.add_argument("--reach-um", type=float, default=6.0,
                   help="a cell's reach: its extent from the centroid + halo (1.3 R0 = 5.1 um, measured bound, + ~0.9 um)")
    p.add_argument("--ns-per-node", type=float, default=22.0)
    p.add_argument("--us-per-vertex-held", type=float, default=0.35, help="membrane forces + integrate, per held vertex")
    p.add_argument("--us-per-vertex-split", type=float, default=4.9,
                   help="links, gather, contact per vertex, split with the slabs (4.9 at update_interval 1, 1.75 at 10)")
    p.add_argument("--bandwidth-gbs", type=float, default=10.0)
    p.add_argument("--latency-us", type=float, default=2.0)
    p.add_argument("--ranks", type=int, nargs="*", default=[1, 2, 10, 50, 100, 200, 1000])
    a = p.parse_args()
    one = model(a, 1)
    print("vessel %g um x %g um, dx %g um, hematocrit %g: %.3g fluid nodes, %.0f cells of %d vertices; reach %g um"
          % (a.length_um, a.diameter_um, a.dx_um, a.hematocrit, one["nodes"], one["cells"], a.vertices, a.reach_um))
    print("%6s %9s %10s %8s %8s %11s %11s %11s %12s %9s %s" % (
        "ranks", "slab um", "nodes/rank", "owned", "ghosts", "fluid ms", "cells ms", "comm ms", "bytes/step",
        "speed-up", ""))
    for n in a.ranks:
        r = model(a, n)
        note = "refused: slab < reach (1D slabs work up to %d ranks)" % int(a.length_um // a.reach_um) if r["refused"] else ""
        print("%6d %9.2f %10.3g %8.1f %8.1f %11.3f %11.3f %11.4f %12.3g %9.1f %s" % (
            n, r["w"], r["nodes"], r["owned"], r["ghosts"], 1e3 * r["t_fluid"], 1e3 * r["t_cells"], 1e3 * r["t_comm"],
            r["bytes"], one["total"] / r["total"], note))


if __name__ == "__main__":
    main()
