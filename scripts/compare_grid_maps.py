#!/usr/bin/env python3
"""Compares a built map_server map (e.g. from `drl_localize --slam --save-map`) with a
reference map of the same frame: for every occupied cell of the built map, the distance to the
nearest occupied cell of the reference (searched up to --max-distance), and how many lie within
--within of one. Both maps are map_server YAML + PGM (P5, negate 0 or 1).

Usage: scripts/compare_grid_maps.py BUILT.yaml REFERENCE.yaml [--within 0.05] [--max-distance 0.5]
"""
import argparse
import math
import os
import sys


def fail(message):
    print(f"compare_grid_maps: {message}", file=sys.stderr)
    sys.exit(2)


def read_yaml(path):
    """The flat keys of a map_server YAML file (image, resolution, origin, negate, thresholds)."""
    keys = {}
    try:
        with open(path, encoding="utf-8") as f:
            for number, line in enumerate(f, 1):
                line = line.split("#", 1)[0].strip()
                if not line:
                    continue
                if ":" not in line:
                    fail(f"{path}:{number}: expected 'key: value'")
                key, value = (part.strip() for part in line.split(":", 1))
                keys[key] = value
    except OSError as e:
        fail(f"cannot read '{path}': {e.strerror}")
    for key in ("image", "resolution", "origin"):
        if key not in keys:
            fail(f"{path}: missing key '{key}'")
    try:
        origin = [float(v) for v in keys["origin"].strip("[]").split(",")]
        resolution = float(keys["resolution"])
        occupied = float(keys.get("occupied_thresh", "0.65"))
        negate = int(keys.get("negate", "0"))
    except ValueError:
        fail(f"{path}: resolution, origin, occupied_thresh and negate must be numbers")
    if len(origin) != 3 or not resolution > 0:
        fail(f"{path}: origin must be [x, y, yaw] and resolution positive")
    if abs(origin[2]) > 1e-9:
        fail(f"{path}: a rotated origin is not supported")
    image = os.path.join(os.path.dirname(path), keys["image"])
    return image, resolution, origin, occupied, negate


def read_pgm(path):
    """Width, height and the pixel bytes of a binary PGM (P5, 8 bit)."""
    try:
        with open(path, "rb") as f:
            data = f.read()
    except OSError as e:
        fail(f"cannot read '{path}': {e.strerror}")
    fields, pos = [], 0
    while len(fields) < 4:
        while pos < len(data) and data[pos : pos + 1].isspace():
            pos += 1
        if data[pos : pos + 1] == b"#":
            while pos < len(data) and data[pos : pos + 1] != b"\n":
                pos += 1
            continue
        start = pos
        while pos < len(data) and not data[pos : pos + 1].isspace():
            pos += 1
        if start == pos:
            fail(f"{path}: truncated PGM header")
        fields.append(data[start:pos])
    if fields[0] != b"P5" or int(fields[3]) > 255:
        fail(f"{path}: not an 8-bit binary PGM (P5)")
    width, height = int(fields[1]), int(fields[2])
    pixels = data[pos + 1 :]
    if len(pixels) < width * height:
        fail(f"{path}: {len(pixels)} pixel bytes, {width} x {height} expected")
    return width, height, pixels


def occupied_cells(yaml_path):
    """Centres (x, y) in metres of the map's occupied cells, and its resolution."""
    image, resolution, origin, threshold, negate = read_yaml(yaml_path)
    width, height, pixels = read_pgm(image)
    centres = []
    for row in range(height):
        for col in range(width):
            value = pixels[row * width + col]
            occupancy = value / 255.0 if negate else (255 - value) / 255.0
            if occupancy > threshold:
                # map_server: the image's top row is the map's highest y.
                x = origin[0] + (col + 0.5) * resolution
                y = origin[1] + (height - row - 0.5) * resolution
                centres.append((x, y))
    return centres, resolution


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    parser.add_argument("built")
    parser.add_argument("reference")
    parser.add_argument("--within", type=float, default=0.05, help="m (default 0.05)")
    parser.add_argument("--max-distance", type=float, default=0.5, help="m (default 0.5)")
    args = parser.parse_args()
    built, _ = occupied_cells(args.built)
    reference, resolution = occupied_cells(args.reference)
    if not built or not reference:
        fail("a map has no occupied cells")
    # The reference's occupied cells in buckets of max-distance: a cell's nearest reference
    # cell within max-distance is in its bucket or one of the eight around it.
    bucket = args.max_distance
    buckets = {}
    for x, y in reference:
        buckets.setdefault((math.floor(x / bucket), math.floor(y / bucket)), []).append((x, y))
    distances, beyond = [], 0
    for x, y in built:
        bx, by = math.floor(x / bucket), math.floor(y / bucket)
        best = math.inf
        for dx in (-1, 0, 1):
            for dy in (-1, 0, 1):
                for rx, ry in buckets.get((bx + dx, by + dy), ()):
                    best = min(best, (rx - x) ** 2 + (ry - y) ** 2)
        if best <= args.max_distance**2:
            distances.append(math.sqrt(best))
        else:
            beyond += 1
    within = sum(d <= args.within for d in distances)
    distances.sort()
    mean = sum(distances) / len(distances) if distances else math.nan
    p95 = distances[int(0.95 * (len(distances) - 1))] if distances else math.nan
    print(f"built occupied cells:     {len(built)}")
    print(f"reference occupied cells: {len(reference)} ({resolution} m)")
    print(f"within {args.within} m of the reference: {within} ({100.0 * within / len(built):.2f} %)")
    print(f"beyond {args.max_distance} m: {beyond}")
    print(f"distance to the reference (cells within {args.max_distance} m): mean "
          f"{1e3 * mean:.1f} mm, median {1e3 * distances[len(distances) // 2]:.1f} mm, "
          f"p95 {1e3 * p95:.1f} mm")
    return 0


if __name__ == "__main__":
    sys.exit(main())
