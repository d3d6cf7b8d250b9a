#!/usr/bin/python3
"""Checks that an mspddp-client SVG is well-formed XML with the three panels of the paper's Fig. 2/3:
the path (with waypoint markers and heading arrows), heading over time, and the segment durations;
that every line and every text (its box estimated from its length) lies on the canvas; and, with
--max-texts N, that it has at most N text elements (long missions must thin their labels).

usage: check_svg.py FILE [MIN_SERIES] [--max-texts N]"""
import re
import sys
import xml.etree.ElementTree as ET

NS = "{http://www.w3.org/2000/svg}"
CHAR_WIDTH = 0.6  # of the font size: a generous average for sans-serif


def text_box(t, font_size):
    """(x0, y0, x1, y1) of a text element, unrotated ones only (None for rotated)."""
    if "rotate" in (t.get("transform") or ""):
        m = re.search(r"translate\(([-\d.]+),([-\d.]+)\)", t.get("transform"))
        x, y = float(m.group(1)), float(m.group(2))
        half = len(t.text or "") * CHAR_WIDTH * font_size / 2
        return (x - font_size, y - half, x, y + half)
    x, y = float(t.get("x")), float(t.get("y"))
    width = len(t.text or "") * CHAR_WIDTH * font_size
    anchor = t.get("text-anchor", "start")
    x0 = x - width if anchor == "end" else x - width / 2 if anchor == "middle" else x
    return (x0, y - font_size, x0 + width, y + 0.25 * font_size)


def main(argv):
    max_texts = None
    if "--max-texts" in argv:
        i = argv.index("--max-texts")
        max_texts = int(argv[i + 1])
        del argv[i:i + 2]
    path, min_series = argv[0], int(argv[1]) if len(argv) > 1 else 1
    root = ET.parse(path).getroot()  # raises on malformed XML
    errors = []
    if root.tag != NS + "svg":
        errors.append(f"root element is {root.tag}, not svg")
    width, height = float(root.get("width")), float(root.get("height"))
    font_size = float(root.get("font-size", "12"))
    text_elements = list(root.iter(NS + "text"))
    texts = " ".join(t.text or "" for t in text_elements)
    for title in ("(a) flight path", "(b) heading", "(c) segment durations", "WP1", "goal"):
        if title not in texts:
            errors.append(f"missing text {title!r}")
    if max_texts is not None and len(text_elements) > max_texts:
        errors.append(f"{len(text_elements)} text elements, more than {max_texts}")
    for t in text_elements:
        x0, y0, x1, y1 = text_box(t, font_size)
        if x0 < 0 or y0 < 0 or x1 > width or y1 > height:
            errors.append(f"text {t.text!r} at ({x0:.0f}, {y0:.0f})-({x1:.0f}, {y1:.0f}) "
                          f"outside the {width:.0f}x{height:.0f} canvas")
    polylines = [p for p in root.iter(NS + "polyline") if len(p.get("points", "").split()) > 1]
    # Per series: the path, the heading curve and one duration line per segment (>= 2 segments).
    if len(polylines) < min_series * 4:
        errors.append(f"only {len(polylines)} polylines with data for {min_series} series")
    for p in polylines:
        for pair in p.get("points").split():
            x, y = (float(v) for v in pair.split(","))
            if not (0 <= x <= width and 0 <= y <= height):
                errors.append(f"point {pair} outside the canvas")
                break
    arrows = list(root.iter(NS + "polygon"))
    if len(arrows) < 3:
        errors.append(f"only {len(arrows)} heading arrows")
    for e in errors:
        print("check_svg: " + e)
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
