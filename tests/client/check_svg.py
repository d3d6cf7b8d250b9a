#!/usr/bin/python3
"""Checks that an mspddp-client SVG is well-formed XML with the three panels of the paper's Fig. 2/3:
the path (with waypoint markers and heading arrows), heading over time, and the segment durations."""
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.w3.org/2000/svg}"


def main(path, min_series):
    root = ET.parse(path).getroot()  # raises on malformed XML
    errors = []
    if root.tag != NS + "svg":
        errors.append(f"root element is {root.tag}, not svg")
    texts = " ".join(t.text or "" for t in root.iter(NS + "text"))
    for title in ("(a) flight path", "(b) heading", "(c) segment durations", "WP1", "goal"):
        if title not in texts:
            errors.append(f"missing text {title!r}")
    polylines = [p for p in root.iter(NS + "polyline") if len(p.get("points", "").split()) > 1]
    # Per series: the path, the heading curve and one duration line per segment (>= 2 segments).
    if len(polylines) < min_series * 4:
        errors.append(f"only {len(polylines)} polylines with data for {min_series} series")
    for p in polylines:
        for pair in p.get("points").split():
            x, y = (float(v) for v in pair.split(","))
            if not (0 <= x <= float(root.get("width")) and 0 <= y <= float(root.get("height"))):
                errors.append(f"point {pair} outside the canvas")
                break
    arrows = list(root.iter(NS + "polygon"))
    if len(arrows) < 3:
        errors.append(f"only {len(arrows)} heading arrows")
    for e in errors:
        print("check_svg: " + e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2]) if len(sys.argv) > 2 else 1))
