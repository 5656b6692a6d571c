#!/usr/bin/python3
"""Independent reference for the material a planar programme removes (dexelmill validate paths).

Usage: shapely_reference.py PROGRAM.json REFERENCE.json
PROGRAM.json: {"outline": [[x, y], ...], "holes": [[[x, y], ...], ...], "radius": R,
               "segments": [{"kind": "feed"|"arc"|"rapid"|"dwell", "from": [x, y], "to": [x, y],
                             "centre": [x, y], "turn": 1|-1, "cuts": true|false}, ...]}   (m)
The workpiece is the outline minus its holes; every segment that cuts (a depth of cut > 0) takes
away the region its tool disc sweeps: the path buffered by the tool radius (round ends), arcs
drawn as polylines of 0.1 deg steps. Writes the material area before and after, and the area
each segment removed (m^2). Uses Debian's python3-shapely (GEOS), nothing of dexelmill.
"""
import json
import math
import sys

from shapely.geometry import LineString, Polygon


def path_points(s, step_deg=0.1):
    if s["kind"] != "arc":
        return [tuple(s["from"]), tuple(s["to"])]
    cx, cy = s["centre"]
    x0, y0 = s["from"]
    x1, y1 = s["to"]
    a0 = math.atan2(y0 - cy, x0 - cx)
    a1 = math.atan2(y1 - cy, x1 - cx)
    r = math.hypot(x0 - cx, y0 - cy)
    sweep = a1 - a0
    if s["turn"] > 0 and sweep <= 0:
        sweep += 2 * math.pi
    if s["turn"] < 0 and sweep >= 0:
        sweep -= 2 * math.pi
    n = max(2, int(abs(math.degrees(sweep)) / step_deg) + 1)
    return [(cx + r * math.cos(a0 + sweep * k / n), cy + r * math.sin(a0 + sweep * k / n)) for k in range(n + 1)]


def main(inp, outp):
    with open(inp) as f:
        prog = json.load(f)
    work = Polygon(prog["outline"], prog.get("holes", []))
    radius = prog["radius"]
    initial = work.area
    removed = []
    for s in prog["segments"]:
        before = work.area
        if s["cuts"] and s["kind"] != "dwell":
            pts = path_points(s)
            swept = LineString(pts).buffer(radius, resolution=256) if pts[0] != pts[-1] or len(pts) > 2 \
                else LineString([pts[0], (pts[0][0] + 1e-12, pts[0][1])]).buffer(radius, resolution=256)
            work = work.difference(swept)
        removed.append(before - work.area)
    with open(outp, "w") as f:
        json.dump({"area_initial_m2": initial, "area_final_m2": work.area, "removed_m2": removed}, f, indent=1)


if __name__ == "__main__":
    if len(sys.argv) != 3:
        sys.exit("usage: shapely_reference.py PROGRAM.json REFERENCE.json")
    main(sys.argv[1], sys.argv[2])
