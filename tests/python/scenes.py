"""Synthetic scenes generated in code for the Python tests: a rectangular room as a
map_server grid with a laser scan ray-cast analytically, and a 3D room of points."""
import math

import numpy as np

import drl


def room_grid(width=8.0, height=5.0, resolution=0.02, boxes=((2.0, 1.0, 0.6, 0.4),
                                                              (5.5, 3.2, 0.5, 0.9))):
    """An occupancy grid of a room (walls one cell thick) with rectangular boxes (x, y, w, h):
    the room spans [0, width] x [0, height], and the walls lie on cell centres (the grid's
    origin is half a cell off -0.5), so the map has no half-cell bias."""
    nx = int(round((width + 1.0) / resolution))
    ny = int(round((height + 1.0) / resolution))
    cells = np.zeros((ny, nx), dtype=np.int8)
    cells[:, :] = 0
    corner = -0.5 - resolution / 2
    xs = corner + (np.arange(nx) + 0.5) * resolution
    ys = corner + (np.arange(ny) + 0.5) * resolution
    gx, gy = np.meshgrid(xs, ys)
    h = resolution / 2 + 1e-9
    walls = ((np.abs(gx) <= h) | (np.abs(gx - width) <= h)) & (gy >= -h) & (gy <= height + h)
    walls |= ((np.abs(gy) <= h) | (np.abs(gy - height) <= h)) & (gx >= -h) & (gx <= width + h)
    for bx, by, bw, bh in boxes:
        inside = (gx >= bx - h) & (gx <= bx + bw + h) & (gy >= by - h) & (gy <= by + bh + h)
        border = inside & ~((gx > bx + h) & (gx < bx + bw - h) & (gy > by + h) & (gy < by + bh - h))
        walls |= border
    cells[walls] = 100
    outside = (gx < -h) | (gx > width + h) | (gy < -h) | (gy > height + h)
    cells[outside] = -1
    return drl.OccupancyGrid(cells, resolution, (corner, corner, 0.0)), (width, height, boxes)


def _segments(room):
    width, height, boxes = room
    segs = [((0, 0), (width, 0)), ((width, 0), (width, height)), ((width, height), (0, height)),
            ((0, height), (0, 0))]
    for bx, by, bw, bh in boxes:
        c = [(bx, by), (bx + bw, by), (bx + bw, by + bh), (bx, by + bh)]
        segs += [(c[i], c[(i + 1) % 4]) for i in range(4)]
    return np.array(segs, dtype=float)


def scan(room, x, y, yaw, beams=360, max_range=10.0, noise=0.0, seed=1):
    """Points (N, 2) in the robot frame where beams from (x, y, yaw) first hit the room."""
    segs = _segments(room)
    a = segs[:, 0, :]
    d = segs[:, 1, :] - a
    rng = np.random.default_rng(seed)
    points = []
    for k in range(beams):
        angle = yaw - math.pi + 2 * math.pi * k / beams
        r = np.array([math.cos(angle), math.sin(angle)])
        denom = r[0] * d[:, 1] - r[1] * d[:, 0]
        with np.errstate(divide="ignore", invalid="ignore"):
            t = ((a[:, 0] - x) * d[:, 1] - (a[:, 1] - y) * d[:, 0]) / denom
            u = ((a[:, 0] - x) * r[1] - (a[:, 1] - y) * r[0]) / denom
        ok = (np.abs(denom) > 1e-12) & (t > 0) & (u >= 0) & (u <= 1)
        if not ok.any():
            continue
        rng_hit = t[ok].min() + noise * rng.standard_normal()
        if rng_hit > max_range:
            continue
        local = angle - yaw
        points.append((rng_hit * math.cos(local), rng_hit * math.sin(local)))
    return np.array(points)


def pose2(x, y, yaw):
    c, s = math.cos(yaw), math.sin(yaw)
    m = np.eye(4)
    m[:2, :2] = [[c, -s], [s, c]]
    m[0, 3], m[1, 3] = x, y
    return m


def yaw_of(m):
    return math.atan2(m[1, 0], m[0, 0])


def room_points_3d(size=(6.0, 4.0, 2.5), spacing=0.05, offset=(0.0, 0.0, 0.0)):
    """Points on the walls, floor, ceiling and a box of a 3D room, (N, 3) float64."""
    sx, sy, sz = size
    pts = []
    u = np.arange(0, sx + 1e-9, spacing)
    v = np.arange(0, sy + 1e-9, spacing)
    w = np.arange(0, sz + 1e-9, spacing)
    for z in (0.0, sz):
        gx, gy = np.meshgrid(u, v)
        pts.append(np.stack([gx.ravel(), gy.ravel(), np.full(gx.size, z)], 1))
    for yv in (0.0, sy):
        gx, gz = np.meshgrid(u, w)
        pts.append(np.stack([gx.ravel(), np.full(gx.size, yv), gz.ravel()], 1))
    for xv in (0.0, sx):
        gy, gz = np.meshgrid(v, w)
        pts.append(np.stack([np.full(gy.size, xv), gy.ravel(), gz.ravel()], 1))
    # A box on the floor: breaks the room's symmetries.
    b = np.arange(0, 1.0 + 1e-9, spacing)
    gx, gz = np.meshgrid(b, b)
    pts.append(np.stack([1.0 + gx.ravel(), np.full(gx.size, 1.0), gz.ravel()], 1))
    gy, gz = np.meshgrid(b[: int(0.6 / spacing)], b)
    pts.append(np.stack([np.full(gy.size, 1.0), 1.0 + gy.ravel(), gz.ravel()], 1))
    return np.concatenate(pts) + np.asarray(offset)


def transform(points, m):
    return points @ m[:3, :3].T + m[:3, 3]


def rotation_z(yaw):
    m = np.eye(4)
    m[:3, :3] = pose2(0, 0, yaw)[:3, :3]
    return m


def pose6(x, y, z, roll, pitch, yaw):
    cr, sr, cp, sp, cy, sy = (math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch),
                              math.cos(yaw), math.sin(yaw))
    m = np.eye(4)
    m[:3, :3] = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array(
        [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    m[:3, 3] = (x, y, z)
    return m
