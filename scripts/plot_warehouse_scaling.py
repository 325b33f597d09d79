#!/usr/bin/env python3
"""How drl's costs grow with the hall (docs/benchmarks.md, "Scale"): the median time of one
global-localization update and of one tracking update against the hall's width, from the JSON
files of benchmarks/bench_warehouse (Google Benchmark's --benchmark_out, one or more runs):

  bench_warehouse --benchmark_out=wh.json --benchmark_out_format=json
  plot_warehouse_scaling.py OUT.png wh.json [more.json ...]

The room (BM_Warehouse_*/room_12m) is drawn at 12 m as the small reference. Exit codes: 0
written, 2 bad input, 3 matplotlib is missing.
"""
import json
import re
import sys

try:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt
except ImportError:
    print("plot_warehouse_scaling: matplotlib is missing (python3-matplotlib)", file=sys.stderr)
    sys.exit(3)

NAME = re.compile(r"^BM_Warehouse_(Tracking|Global)/(room|warehouse)_(\d+)m/")


def medians(paths):
    """{kind: {width_m: median real time in ms}} from the benchmark JSON files."""
    out = {"Tracking": {}, "Global": {}}
    for path in paths:
        try:
            with open(path, encoding="utf-8") as f:
                runs = json.load(f)["benchmarks"]
        except (OSError, ValueError, KeyError) as e:
            print(f"plot_warehouse_scaling: {path}: not a benchmark JSON file ({e})",
                  file=sys.stderr)
            sys.exit(2)
        for run in runs:
            m = NAME.match(run.get("name", ""))
            if not m or run.get("aggregate_name") != "median":
                continue
            scale = {"ns": 1e-6, "us": 1e-3, "ms": 1.0, "s": 1e3}[run.get("time_unit", "ns")]
            out[m.group(1)][int(m.group(3))] = run["real_time"] * scale
    return out


def main(argv):
    if len(argv) < 3:
        print(__doc__, file=sys.stderr)
        return 2
    data = medians(argv[2:])
    if not data["Global"] and not data["Tracking"]:
        print("plot_warehouse_scaling: no BM_Warehouse_* medians in the input", file=sys.stderr)
        return 2
    fig, ax = plt.subplots(figsize=(7, 4.5))
    for kind, style in (("Global", "o-"), ("Tracking", "s-")):
        widths = sorted(data[kind])
        if widths:
            ax.plot(widths, [data[kind][w] for w in widths], style,
                    label=f"{kind.lower()} update (median)")
    ax.set_xscale("log")
    ax.set_yscale("log")
    ax.set_xlabel("hall width (m); 12 m: the simulator's room")
    ax.set_ylabel("time per update (ms)")
    ax.set_title("drl in synthetic warehouses (5 cm cells, 360 deg 30 m laser)")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend()
    fig.tight_layout()
    try:
        fig.savefig(argv[1], dpi=100)
    except OSError as e:
        print(f"plot_warehouse_scaling: cannot write {argv[1]}: {e}", file=sys.stderr)
        return 2
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv))
