#!/usr/bin/env python3
"""The evaluation figure of drl_evaluate (docs/evaluation.md): the estimated and ground-truth
paths in the xy plane, optionally over the occupancy grid, and the translation and rotation
errors over time, each with its mean (estimate blue, ground truth green, start red).

drl_evaluate --plot OUT.png runs this script on files it writes to a scratch folder; it can also
be run by hand on a CSV of `drl_evaluate --errors-csv`:

  plot_evaluation.py OUT.png --errors ERRORS.csv [--estimate EST.csv] [--ground-truth GT.csv]
                     [--map CODES.png --map-resolution R --map-origin X Y YAW]
                     [--title TEXT] [--width PX]

ERRORS.csv   t,trans_err_m,rot_err_deg,est_x,est_y,est_yaw_rad,gt_x,gt_y,gt_yaw_rad, one row per
             scored estimate (drl_evaluate --errors-csv).
EST.csv      t,x,y of every estimate (scored or not); default: the est_x, est_y columns.
GT.csv       t,x,y of the ground truth as compared (corrected, aligned, offset); only its part
             within the estimate's time span is drawn. Default: the gt_x, gt_y columns.
CODES.png    8-bit grey occupancy grid, top row first: 0 (free) .. 100 (occupied), 255 unknown;
             R metres per cell, X Y YAW the pose of the lower-left corner of the grid.

Exit codes: 0 written, 2 bad input, 3 matplotlib (or numpy) is missing.
"""
import argparse
import csv
import math
import os
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
    import numpy as np
    from matplotlib.transforms import Affine2D
except ImportError as e:  # pragma: no cover - depends on the machine
    sys.stderr.write(f"plot_evaluation.py: {e}: install python3-matplotlib (and python3-numpy)\n")
    sys.exit(3)

DPI = 100
BLUE, GREEN, RED, ORANGE = "#1f5fbf", "#2ca02c", "#d62728", "#ff7f0e"


class InputError(Exception):
    pass


def px(pixels):
    """Line widths and marker sizes are given in pixels of the output image."""
    return pixels * 72.0 / DPI


def format_significant(v, digits=3):
    """At least `digits` significant digits and at most 6 decimals: 12.5, 0.470, 0.000300."""
    if not math.isfinite(v):
        return "n/a"
    if abs(v) < 5e-7:
        v = 0.0  # below the 6 decimals shown: rounding noise, not "0.000000"
    magnitude = 0 if v == 0 else math.floor(math.log10(abs(v)))
    s = "%.*f" % (min(max(digits - 1 - magnitude, 0), 6), v)
    return s[1:] if s.startswith("-") and not s.strip("-0.") else s  # no "-0.00"


def read_csv(path, columns):
    try:
        with open(path, newline="") as f:
            rows = list(csv.DictReader(f))
    except OSError as e:
        raise InputError(f"cannot read '{path}': {e.strerror}")
    out = {c: [] for c in columns}
    for n, row in enumerate(rows, 2):
        for c in columns:
            try:
                out[c].append(float(row[c]))
            except (KeyError, TypeError, ValueError):
                raise InputError(f"'{path}' line {n}: column '{c}' missing or not a number")
    return {c: np.array(v) for c, v in out.items()}


def mean_std(values):
    if len(values) == 0:
        return math.nan, math.nan
    return float(np.mean(values)), float(np.std(values, ddof=1)) if len(values) > 1 else 0.0


def break_at_gaps(t, y):
    """Samples further apart than 5x the median spacing are not joined: a line across an
    unscored stretch would suggest errors that were never measured."""
    if len(t) < 2:
        return t, y
    limit = 5.0 * max(float(np.median(np.diff(t))), 1e-6)
    gaps = np.nonzero(np.diff(t) > limit)[0] + 1
    return np.insert(t, gaps, np.nan), np.insert(y, gaps, np.nan)


def view_limits(xs, ys, have_map, box_w, box_h):
    xmin, xmax = float(np.min(xs)), float(np.max(xs))
    ymin, ymax = float(np.min(ys)), float(np.max(ys))
    # Over a map: 30% of the extent plus 2 m, so the walls the laser was matched against are in
    # view (rooms are usually larger than the driven path); else 10% plus half a metre.
    extent = max(xmax - xmin, ymax - ymin)
    margin = 0.3 * extent + 2.0 if have_map else 0.1 * extent + 0.5
    return xmin - margin, xmax + margin, ymin - margin, ymax + margin


def fit_aspect(limits, box_w, box_h):
    """Grows one span so that one metre is as long along x as along y in the box."""
    xmin, xmax, ymin, ymax = limits
    cx, cy = 0.5 * (xmin + xmax), 0.5 * (ymin + ymax)
    xs, ys = xmax - xmin, ymax - ymin
    if xs / ys < box_w / box_h:
        xs = ys * box_w / box_h
    else:
        ys = xs * box_h / box_w
    return cx - xs / 2, cx + xs / 2, cy - ys / 2, cy + ys / 2


def draw_map(ax, args, limits, box_w):
    try:
        codes = plt.imread(args.map)
    except (OSError, ValueError, SyntaxError) as e:
        raise InputError(f"cannot read map image '{args.map}': {e}")
    if codes.ndim != 2:
        raise InputError(f"map image '{args.map}' is not a grey image")
    # imread gives PNG grey levels in [0, 1].
    occ = np.rint(codes * 255.0).astype(np.int16)[::-1]  # row 0 = the bottom row of cells
    occ[occ > 100] = -1  # unknown
    res = args.map_resolution
    ox, oy, yaw = args.map_origin
    c, s = math.cos(yaw), math.sin(yaw)
    # Only the cells under the view: corners of the view in the grid's own frame.
    xmin, xmax, ymin, ymax = limits
    corners = [(x - ox, y - oy) for x in (xmin, xmax) for y in (ymin, ymax)]
    local = [(c * dx + s * dy, -s * dx + c * dy) for dx, dy in corners]
    i0 = max(int(math.floor(min(p[0] for p in local) / res)) - 1, 0)
    i1 = min(int(math.ceil(max(p[0] for p in local) / res)) + 1, occ.shape[1])
    j0 = max(int(math.floor(min(p[1] for p in local) / res)) - 1, 0)
    j1 = min(int(math.ceil(max(p[1] for p in local) / res)) + 1, occ.shape[0])
    if i1 <= i0 or j1 <= j0:
        return
    occ = occ[j0:j1, i0:i1]
    # When a pixel spans several cells, the most occupied of k x k cells is shown: walls one cell
    # thick would otherwise alias away when the map is drawn at less than a pixel per cell.
    pixel = (xmax - xmin) / box_w
    k = min(max(int(math.ceil(pixel / res - 1e-9)), 1), 8)
    if k > 1:
        h, w = occ.shape
        padded = np.full((-(-h // k) * k, -(-w // k) * k), -1, dtype=np.int16)
        padded[:h, :w] = occ
        occ = padded.reshape(padded.shape[0] // k, k, padded.shape[1] // k, k).max(axis=(1, 3))
    # Free white, occupied dark grey, scale-mode values in between, unknown light grey.
    grey = np.where(occ < 0, 214, np.rint(255.0 - np.clip(occ, 0, 100) / 100.0 * 215.0))
    rgb = np.repeat((grey / 255.0)[:, :, None], 3, axis=2)
    extent = (i0 * res, (i0 + occ.shape[1] * k) * res, j0 * res, (j0 + occ.shape[0] * k) * res)
    image = ax.imshow(rgb, origin="lower", extent=extent, interpolation="nearest", zorder=0)
    image.set_transform(Affine2D().rotate(yaw).translate(ox, oy) + ax.transData)


def error_strip(ax, t, values, colour, ylabel, unit, span, time_label):
    vmax = float(np.max(values)) if len(values) else 0.0
    if not vmax > 0:
        vmax = 1.0
    tx, vy = break_at_gaps(t, values)
    ax.plot(tx, vy, color=colour, lw=px(2.0), marker="o" if len(t) <= 1500 else None,
            ms=px(3.6), zorder=2)
    mean = float(np.mean(values)) if len(values) else math.nan
    if math.isfinite(mean):
        sep = "" if unit == "\u00b0" else " "  # no space before the degree sign
        ax.axhline(mean, color=ORANGE, lw=px(2.0), ls=(0, (4.5, 3.5)), zorder=3,
                   label=f"mean {format_significant(mean)}{sep}{unit}")
        ax.legend(loc="upper right", framealpha=0.9)
    ax.set_xlim(0.0, span)
    ax.set_ylim(0.0, 1.08 * vmax)
    ax.set_ylabel(ylabel)
    ax.grid(True, color="#e0e0e0", lw=px(1.0))
    if time_label:
        ax.set_xlabel("time since the first estimate (s)")


def render(args):
    err = read_csv(args.errors, ["t", "trans_err_m", "rot_err_deg", "est_x", "est_y", "gt_x",
                                 "gt_y"])
    est = (read_csv(args.estimate, ["t", "x", "y"]) if args.estimate else
           {"t": err["t"], "x": err["est_x"], "y": err["est_y"]})
    gt = (read_csv(args.ground_truth, ["t", "x", "y"]) if args.ground_truth else
          {"t": err["t"], "x": err["gt_x"], "y": err["gt_y"]})
    if len(est["t"]) == 0:
        raise InputError("the estimated trajectory is empty")
    if args.map and (args.map_resolution is None or args.map_origin is None):
        raise InputError("--map needs --map-resolution and --map-origin")
    t0, t1 = float(np.min(est["t"])), float(np.max(est["t"]))
    inside = (gt["t"] >= t0 - 1e-6) & (gt["t"] <= t1 + 1e-6)
    gx, gy = gt["x"][inside], gt["y"][inside]

    width = max(600, args.width)
    left, right = 130, width - 40
    box_w = right - left
    limits = view_limits(np.concatenate([est["x"], gx]), np.concatenate([est["y"], gy]),
                         bool(args.map), box_w, 1)
    box_h = min(max(round(box_w * (limits[3] - limits[2]) / (limits[1] - limits[0])), 320), 900)
    limits = fit_aspect(limits, box_w, box_h)
    top0 = 80
    top1 = top0 + box_h
    s1a, s1b = top1 + 90, top1 + 300
    s2a, s2b = s1b + 50, s1b + 260
    height = s2b + 80

    fig = plt.figure(figsize=(width / DPI, height / DPI), dpi=DPI)

    def axes(y0, y1):
        return fig.add_axes([left / width, 1 - y1 / height, box_w / width, (y1 - y0) / height])

    title = args.title or os.path.basename(args.errors)
    fig.text(0.5, 1 - 14 / height, title, ha="center", va="top", fontsize=15)
    tm, ts = mean_std(err["trans_err_m"] * 1000.0)
    rm, rs = mean_std(err["rot_err_deg"])
    subtitle = (f"translation {format_significant(tm)} \u00b1 {format_significant(ts)} mm   "
                f"rotation {format_significant(rm)} \u00b1 {format_significant(rs)}\u00b0   "
                f"scored {len(err['t'])} / {len(est['t'])}")
    fig.text(0.5, 1 - 46 / height, subtitle, ha="center", va="top", fontsize=12, color="#444444")

    path = axes(top0, top1)
    path.set_xlim(limits[0], limits[1])
    path.set_ylim(limits[2], limits[3])
    path.set_aspect("equal", adjustable="datalim")
    if args.map:
        path.set_facecolor("#d6d6d6")  # outside the grid: as unknown cells
        draw_map(path, args, limits, box_w)
    path.grid(True, color="#bec8e6" if args.map else "#e0e0e0", lw=px(1.0), zorder=1)
    path.set_axisbelow(False)
    # Ground truth wider and underneath, so it stays visible as a halo where the two coincide.
    path.plot(gx, gy, color=GREEN, lw=px(6.5), solid_capstyle="round", zorder=2,
              label="ground truth")
    many = len(est["x"]) > 3000
    path.plot(est["x"], est["y"], color=BLUE, lw=px(1.6), marker=None if many else "o",
              ms=px(3.2), mew=0, zorder=3, label=f"estimate ({len(est['x'])} poses)")
    path.plot(est["x"][:1], est["y"][:1], ls="none", marker="o", ms=px(14.0), mfc="none",
              mec=RED, mew=px(2.5), zorder=4, label="start")
    path.set_xlabel("x (m)")
    path.set_ylabel("y (m)")
    handles, labels = path.get_legend_handles_labels()
    order = [1, 0, 2]  # estimate, ground truth, start
    path.legend([handles[i] for i in order], [labels[i] for i in order], loc="upper right",
                framealpha=0.9)

    t = err["t"] - t0
    span = max(t1 - t0, 1e-3)
    error_strip(axes(s1a, s1b), t, err["trans_err_m"] * 1000.0, BLUE, "translation (mm)", "mm",
                span, False)
    error_strip(axes(s2a, s2b), t, err["rot_err_deg"], RED, "rotation (\u00b0)", "\u00b0", span,
                True)
    return fig


def main(argv):
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0],
                                formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("output", help="PNG file to write")
    p.add_argument("--errors", required=True, help="CSV of drl_evaluate --errors-csv")
    p.add_argument("--estimate", help="CSV t,x,y of every estimate")
    p.add_argument("--ground-truth", help="CSV t,x,y of the ground truth as compared")
    p.add_argument("--map", help="occupancy codes as an 8-bit grey PNG (top row first)")
    p.add_argument("--map-resolution", type=float, help="metres per cell")
    p.add_argument("--map-origin", type=float, nargs=3, metavar=("X", "Y", "YAW"),
                   help="pose of the grid's lower-left corner (m, rad)")
    p.add_argument("--title", default="", help="figure title")
    p.add_argument("--width", type=int, default=1200, help="image width in pixels")
    args = p.parse_args(argv)
    try:
        fig = render(args)
        # Written beside the target and renamed: a failed write leaves no partial figure.
        tmp = f"{args.output}.tmp.{os.getpid()}.png"
        try:
            fig.savefig(tmp, dpi=DPI, format="png")
            os.replace(tmp, args.output)
        except OSError as e:
            if os.path.exists(tmp):
                os.remove(tmp)
            raise InputError(f"cannot write '{args.output}': {e.strerror}")
    except InputError as e:
        sys.stderr.write(f"plot_evaluation.py: error: {e}\n")
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
