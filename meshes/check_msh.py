#!/usr/bin/python3
"""Check a 2D gmsh MSH 2.2 (ASCII) mesh for the deal.II FE application.

Checks: format version 2.2; every node has z = 0; the only 2D elements are
4-node quadrilaterals (type 3) and the only 1D elements are 2-node lines
(type 1); every quad carries one of the expected physical surface tags and
every line one of the expected physical curve tags; every expected tag is
used; every line element lies on the boundary of the quad mesh; no edge is
shared by more than two quads and no quad is degenerate or inverted.
Prints cell counts per physical surface, line counts per physical curve,
boundary edges without a physical curve (deal.II boundary id 0) and the
quality (interior angles, edge aspect ratio, scaled Jacobian).

usage: check_msh.py FILE.msh --surfaces 1[,2] --curves 1,2[,3,4]
exit 0 when all checks pass, 1 when one fails, 2 on bad usage or unreadable file.
"""
import argparse
import math
import sys
from collections import Counter, defaultdict


def parse(path):
    with open(path) as f:
        lines = f.read().split("\n")
    pos = {}
    for i, line in enumerate(lines):
        s = line.strip()
        if s.startswith("$") and not s.startswith("$End"):
            pos[s] = i
    for key in ("$MeshFormat", "$Nodes", "$Elements"):
        if key not in pos:
            raise ValueError(f"no {key} section")
    version = lines[pos["$MeshFormat"] + 1].split()
    if version[0] != "2.2" or version[1] != "0":
        raise ValueError(f"MSH format {version[0]} (file type {version[1]}); want 2.2 ASCII")
    i = pos["$Nodes"] + 1
    n = int(lines[i])
    nodes = {}
    for line in lines[i + 1:i + 1 + n]:
        t = line.split()
        nodes[int(t[0])] = (float(t[1]), float(t[2]), float(t[3]))
    i = pos["$Elements"] + 1
    n = int(lines[i])
    elements = []
    for line in lines[i + 1:i + 1 + n]:
        t = [int(v) for v in line.split()]
        etype, ntags = t[1], t[2]
        tags = t[3:3 + ntags]
        elements.append((t[0], etype, tags[0] if tags else 0, t[3 + ntags:]))
    return nodes, elements


def quad_quality(p):
    """interior angles (deg), edge aspect ratio, scaled Jacobian, signed area"""
    angles, sj = [], []
    edges = [math.dist(p[k], p[(k + 1) % 4]) for k in range(4)]
    area = 0.5 * sum(p[k][0] * p[(k + 1) % 4][1] - p[(k + 1) % 4][0] * p[k][1] for k in range(4))
    sign = 1.0 if area >= 0 else -1.0
    for k in range(4):
        a, b, c = p[k - 1], p[k], p[(k + 1) % 4]
        u = (c[0] - b[0], c[1] - b[1])
        v = (a[0] - b[0], a[1] - b[1])
        lu, lv = math.hypot(*u), math.hypot(*v)
        if lu == 0 or lv == 0:
            return None
        cross = sign * (u[0] * v[1] - u[1] * v[0]) / (lu * lv)
        dot = (u[0] * v[0] + u[1] * v[1]) / (lu * lv)
        sj.append(cross)
        ang = math.degrees(math.atan2(cross, dot))
        angles.append(ang if ang >= 0 else ang + 360.0)
    return angles, max(edges) / min(edges), min(sj), area


def main():
    ap = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    ap.add_argument("mesh")
    ap.add_argument("--surfaces", default="1", help="expected physical surface tags, e.g. 1,2")
    ap.add_argument("--curves", default="1,2", help="expected physical curve tags, e.g. 1,2,3,4")
    ap.add_argument("--quiet", action="store_true")
    try:
        args = ap.parse_args()
        want_s = {int(v) for v in args.surfaces.split(",") if v}
        want_c = {int(v) for v in args.curves.split(",") if v}
    except ValueError as e:
        print(f"check_msh.py: bad tag list: {e}", file=sys.stderr)
        return 2
    try:
        nodes, elements = parse(args.mesh)
    except (OSError, ValueError, IndexError) as e:
        print(f"check_msh.py: {args.mesh}: cannot read: {e}", file=sys.stderr)
        return 2

    errors = []
    bad_z = [k for k, x in nodes.items() if x[2] != 0.0]
    if bad_z:
        errors.append(f"{len(bad_z)} nodes with z != 0")
    types = Counter(e[1] for e in elements)
    allowed = {1: "line", 3: "quad", 15: "point"}
    for t, c in types.items():
        if t not in allowed:
            errors.append(f"{c} elements of type {t} (only 1 = line, 3 = quad, 15 = point allowed)")

    quads = [e for e in elements if e[1] == 3]
    lines = [e for e in elements if e[1] == 1]
    if not quads:
        errors.append("no quadrilaterals")
    cells = Counter(e[2] for e in quads)
    segs = Counter(e[2] for e in lines)
    for tag in set(cells) - want_s:
        errors.append(f"{cells[tag]} quads with physical surface {tag} (expected {sorted(want_s)})")
    for tag in want_s - set(cells):
        errors.append(f"physical surface {tag} has no quads")
    for tag in set(segs) - want_c:
        errors.append(f"{segs[tag]} lines with physical curve {tag} (expected {sorted(want_c)})")
    for tag in want_c - set(segs):
        errors.append(f"physical curve {tag} has no lines")

    edge_use = defaultdict(int)
    worst = {"min_angle": 180.0, "max_angle": 0.0, "aspect": 1.0, "sj": 1.0}
    n_inv = 0
    for e in quads:
        if len(e[3]) != 4:
            errors.append(f"quad {e[0]} has {len(e[3])} nodes")
            continue
        try:
            p = [nodes[v][:2] for v in e[3]]
        except KeyError as k:
            errors.append(f"quad {e[0]} refers to missing node {k}")
            continue
        for k in range(4):
            edge_use[frozenset((e[3][k], e[3][(k + 1) % 4]))] += 1
        q = quad_quality(p)
        if q is None:
            errors.append(f"quad {e[0]} has a zero-length edge")
            continue
        angles, aspect, sj, area = q
        if area < 0:
            n_inv += 1
        if sj <= 0:
            errors.append(f"quad {e[0]} is not convex (scaled Jacobian {sj:.3f})")
        worst["min_angle"] = min(worst["min_angle"], min(angles))
        worst["max_angle"] = max(worst["max_angle"], max(angles))
        worst["aspect"] = max(worst["aspect"], aspect)
        worst["sj"] = min(worst["sj"], sj)
    over = [k for k, c in edge_use.items() if c > 2]
    if over:
        errors.append(f"{len(over)} edges shared by more than two quads")
    boundary = {k for k, c in edge_use.items() if c == 1}
    tagged = set()
    for e in lines:
        k = frozenset(e[3])
        if k not in boundary:
            errors.append(f"line {e[0]} (physical {e[2]}) is not a boundary edge of the quad mesh")
        tagged.add(k)
    untagged = len(boundary - tagged)

    if not args.quiet:
        total = sum(cells.values())
        per = ", ".join(f"surface {t}: {c}" for t, c in sorted(cells.items()))
        print(f"{args.mesh}: {len(nodes)} nodes, {total} quads ({per})")
        print("  boundary lines: " + ", ".join(f"curve {t}: {c}" for t, c in sorted(segs.items()))
              + f"; untagged boundary edges (id 0): {untagged}")
        print(f"  quality: angles {worst['min_angle']:.1f}..{worst['max_angle']:.1f} deg, "
              f"max edge ratio {worst['aspect']:.2f}, min scaled Jacobian {worst['sj']:.3f}"
              + (f", {n_inv} clockwise quads" if n_inv else ""))
    for msg in errors[:10]:
        print(f"check_msh.py: {args.mesh}: {msg}", file=sys.stderr)
    if len(errors) > 10:
        print(f"check_msh.py: {args.mesh}: ... and {len(errors) - 10} more errors", file=sys.stderr)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
