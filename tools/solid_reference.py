#!/usr/bin/python3
"""Independent reference for the volume a G-code programme removes from a solid block.

Usage: solid_reference.py BLOCK.json PROGRAMME.ngc [REFERENCE.json]
BLOCK.json: {"outline": [[x, y], ...], "holes": [[[x, y], ...], ...], "z": [bottom, top],
             "radius": R, "units": "mm"|"inch", "origin": [x, y], "top_z": Z}   (m)
  as dexelmill's scenario has them: workpiece.outline/holes/z, tool.radius and the machine map
  (machine.units, machine.origin, machine.top_z: the programme's point (X, Y, Z) is the tool tip
  at (X u - origin.x, Y u - origin.y) and at the height z_top - (top_z - Z u)).
  With "corner_radius" > 0 (a ball or bull nose): a height map of --cell (default 0.02 mm) instead.

LinuxCNC's own interpreter (rs274 -g, run here in a private directory) turns the programme into
its canonical moves; every move (feeds, arcs, rapids) is a flat end mill's tip travelling along a
line or a helix. A three-axis flat end mill removes, at each height z, the union of the discs of
radius R centred on the points of its path where its tip is at or below z. The block is cut into
slices of `--dz` (default 0.05 mm) and, at each slice's middle, that union (the path's pieces
below the level, buffered by R with GEOS, 64 segments a quarter circle: a disc 1e-4 small) is intersected with the block's outline: the removed
volume is the sum of the areas times dz. Arcs are drawn as polylines of 0.25 deg steps (the
chord's sagitta at R = 2 mm is 0.02 um). Uses Debian's python3-shapely, nothing of dexelmill.
Writes (or prints) {"volume_initial_m3", "volume_removed_m3"}.
"""
import json
import math
import os
import re
import shutil
import subprocess
import sys
import tempfile

from shapely.geometry import LineString, Point, Polygon
from shapely.ops import unary_union


def canonical(programme):
    """rs274's canonical commands for the programme, run where it cannot touch anything shared."""
    work = tempfile.mkdtemp(prefix="solid_reference_")
    try:
        env = dict(os.environ, HOME=work)
        src = os.path.abspath(programme)
        out = subprocess.run(["rs274", "-g", src], cwd=os.path.dirname(src), env=env, input="",
                             capture_output=True, text=True, timeout=120)
        return out.stdout
    finally:
        shutil.rmtree(work, ignore_errors=True)


def moves(text, block):
    """The tool tip's path as 3D polylines in the block's frame (m): a list of point lists."""
    unit = 1e-3
    ox, oy = block.get("origin", [0.0, 0.0])
    top_z = block.get("top_z", 0.0)
    z_top = block["z"][1]
    pos = (0.0, 0.0, 0.0)  # rs274 starts at the origin, in programme units
    plane = (0, 1, 2)  # (first, second, third) axes of ARC_FEED: XY; XZ is (Z, X, Y), YZ (Y, Z, X)

    def to_block(p):
        return (p[0] * unit - ox, p[1] * unit - oy, z_top - (top_z - p[2] * unit))

    number = r"[-+]?[0-9]*\.?[0-9]+(?:[eE][-+]?[0-9]+)?"
    paths = []
    for line in text.splitlines():
        m = re.search(r"([A-Z_]+)\((.*)\)", line)
        if not m:
            continue
        name, args = m.group(1), m.group(2)
        v = [float(x) for x in re.findall(number, args)]
        if name == "SELECT_PLANE":
            plane = (2, 0, 1) if "XZ" in args else (1, 2, 0) if "YZ" in args else (0, 1, 2)
        elif name == "USE_LENGTH_UNITS":
            unit = 0.0254 if "INCHES" in args else 0.01 if "CM" in args else 1e-3
        elif name in ("STRAIGHT_FEED", "STRAIGHT_TRAVERSE"):
            end = (v[0], v[1], v[2])
            paths.append([to_block(pos), to_block(end)])
            pos = end
        elif name == "ARC_FEED":
            # first_end, second_end, first_axis, second_axis, rotation, axis_end_point, in the
            # plane's (first, second) coordinates; the third axis moves linearly
            fa, sa, ta = plane
            x1, y1, cx, cy, rot, z1 = v[0], v[1], v[2], v[3], int(v[4]), v[5]
            a0 = math.atan2(pos[sa] - cy, pos[fa] - cx)
            a1 = math.atan2(y1 - cy, x1 - cx)
            r0 = math.hypot(pos[fa] - cx, pos[sa] - cy)
            r1 = math.hypot(x1 - cx, y1 - cy)
            sweep = a1 - a0
            turns = abs(rot) - 1
            if rot > 0:
                while sweep <= 1e-12:
                    sweep += 2 * math.pi
                sweep += 2 * math.pi * turns
            else:
                while sweep >= -1e-12:
                    sweep -= 2 * math.pi
                sweep -= 2 * math.pi * turns
            n = max(2, int(abs(math.degrees(sweep)) / 0.25) + 1)
            pts = []
            for k in range(n + 1):
                w = k / n
                a = a0 + w * sweep
                r = r0 + w * (r1 - r0)
                p = [0.0, 0.0, 0.0]
                p[fa], p[sa], p[ta] = cx + r * math.cos(a), cy + r * math.sin(a), pos[ta] + w * (z1 - pos[ta])
                pts.append(to_block(tuple(p)))
            paths.append(pts)
            end = [0.0, 0.0, 0.0]
            end[fa], end[sa], end[ta] = x1, y1, z1
            pos = tuple(end)
    return paths


def below(paths, z):
    """The pieces of the paths where the tip is at or below z, as 2D polylines (or points)."""
    pieces = []
    for pts in paths:
        run = []
        for (a, b) in zip(pts[:-1], pts[1:]):
            za, zb = a[2], b[2]
            if za > z and zb > z:
                if run:
                    pieces.append(run)
                    run = []
                continue
            # The part of a -> b at or below z.
            s0, s1 = 0.0, 1.0
            if za > z:
                s0 = (z - za) / (zb - za)
            if zb > z:
                s1 = (z - za) / (zb - za)
            p0 = (a[0] + s0 * (b[0] - a[0]), a[1] + s0 * (b[1] - a[1]))
            p1 = (a[0] + s1 * (b[0] - a[0]), a[1] + s1 * (b[1] - a[1]))
            if not run:
                run = [p0]
            elif run[-1] != p0:
                pieces.append(run)
                run = [p0]
            run.append(p1)
            if s1 < 1.0:
                pieces.append(run)
                run = []
        if run:
            pieces.append(run)
    return pieces


def removed_volume(block, paths, dz):
    work = Polygon(block["outline"], block.get("holes", []))
    radius = block["radius"]
    bottom, top = block["z"]
    n = max(1, int(round((top - bottom) / dz)))
    dz = (top - bottom) / n
    lowest = min((p[2] for pts in paths for p in pts), default=top)
    # The z ranges of the moves' pieces: between two levels that no piece spans the union is the
    # same (a pocket's flat passes), and the last area is taken again.
    spans = sorted((min(a[2], b[2]), max(a[2], b[2])) for pts in paths for a, b in zip(pts[:-1], pts[1:]))
    volume = 0.0
    area = None
    z_prev = None
    for k in range(n):
        z = top - (k + 0.5) * dz
        if z < lowest:
            break
        if area is not None and not any(lo <= z_prev and hi >= z for lo, hi in spans):
            volume += area * dz
            z_prev = z
            continue
        z_prev = z
        shapes = []
        for run in below(paths, z):
            if len(run) == 1 or all(p == run[0] for p in run):
                shapes.append(Point(run[0]).buffer(radius, resolution=64))
            else:
                shapes.append(LineString(run).buffer(radius, resolution=64))
        area = work.intersection(unary_union(shapes)).area if shapes else 0.0
        volume += area * dz
    return work.area * (top - bottom), volume


def removed_volume_profile(block, paths, cell):
    """A ball- or bull-nose end mill (block["corner_radius"] > 0): the block's top as a height map of
    `cell` (m) squares, lowered at every point of the path (sampled at cell / 2) to the tool's
    surface, tip + the bottom's profile at the distance from the axis (flat to R - Rc, then the
    corner's quarter circle). A minimum envelope on a finer grid than dexelmill's, with numpy;
    the cells' centres inside the outline count."""
    import numpy as np
    from shapely import vectorized
    radius, rc = block["radius"], block["corner_radius"]
    flat = radius - rc
    bottom, top = block["z"]
    work = Polygon(block["outline"], block.get("holes", []))
    x0, y0, x1, y1 = work.bounds
    nx, ny = int(math.ceil((x1 - x0) / cell)), int(math.ceil((y1 - y0) / cell))
    xs = x0 + (np.arange(nx) + 0.5) * cell
    ys = y0 + (np.arange(ny) + 0.5) * cell
    gx, gy = np.meshgrid(xs, ys)
    inside = vectorized.contains(work, gx, gy)
    height = np.full((ny, nx), top)
    w = int(math.ceil(radius / cell)) + 1
    for pts in paths:
        for a, b in zip(pts[:-1], pts[1:]):
            if min(a[2], b[2]) >= top:
                continue
            n = max(1, int(math.ceil(math.dist(a, b) / (0.5 * cell))))
            for k in range(n + 1):
                s = k / n
                px, py, pz = (a[i] + s * (b[i] - a[i]) for i in range(3))
                if pz >= top:
                    continue
                i, j = int((px - x0) / cell), int((py - y0) / cell)
                i0, i1, j0, j1 = max(0, i - w), min(nx, i + w + 1), max(0, j - w), min(ny, j + w + 1)
                if i0 >= i1 or j0 >= j1:
                    continue
                dx = xs[i0:i1][None, :] - px
                dy = ys[j0:j1][:, None] - py
                rho = np.sqrt(dx * dx + dy * dy)
                s_c = np.clip(rho - flat, 0.0, rc)
                surface = np.where(rho <= flat, 0.0, rc - np.sqrt(np.maximum(0.0, rc * rc - s_c * s_c)))
                surface = np.where(rho <= radius, pz + surface, np.inf)
                win = height[j0:j1, i0:i1]
                np.minimum(win, np.maximum(surface, bottom), out=win)
    removed = float(np.sum((top - height)[inside])) * cell * cell
    return work.area * (top - bottom), removed


def main(argv):
    args = [a for a in argv if not a.startswith("--dz=") and not a.startswith("--cell=")]
    dz = next((float(a[5:]) for a in argv if a.startswith("--dz=")), 0.05e-3)
    if len(args) not in (2, 3):
        sys.exit("usage: solid_reference.py BLOCK.json PROGRAMME.ngc [REFERENCE.json] [--dz=M]")
    with open(args[0]) as f:
        block = json.load(f)
    paths = moves(canonical(args[1]), block)
    if not paths:
        sys.exit(f"{args[1]}: rs274 gave no motion")
    if block.get("corner_radius", 0.0) > 0.0:
        initial, removed = removed_volume_profile(block, paths, next(
            (float(a[7:]) for a in argv if a.startswith("--cell=")), 20e-6))
    else:
        initial, removed = removed_volume(block, paths, dz)
    result = {"volume_initial_m3": initial, "volume_removed_m3": removed}
    if len(args) == 3:
        with open(args[2], "w") as f:
            json.dump(result, f, indent=1)
    else:
        print(json.dumps(result))


if __name__ == "__main__":
    main(sys.argv[1:])
