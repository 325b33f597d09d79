#!/usr/bin/env python3
"""Fails when an include points up a layer, runs in a circle, or a third-party library is
included outside the adapters. Layers (docs/architecture.md), lowest first; a header may
include its own folder and any folder of a lower rank, never a sibling of the same rank:

  core < io, sensors, filters < search < registration < validation < global, mapping
       < pipeline < adapters, node < replay < eval < sim (tooling, tools/include)

It also fails on a header that uses Eigen without including an Eigen header, itself or through
the drl headers it includes: the header check (tests/headers) compiles each header alone but
with <Eigen/Core> precompiled in front of it, so it could not see that mistake.

Usage: check_layers.py [ROOT]   (ROOT defaults to the repository this script is in)
"""
import pathlib
import re
import sys

RANK = {
    "core": 0,
    "io": 1, "sensors": 1, "filters": 1,
    "search": 2,
    "registration": 3,
    "validation": 4,
    "global": 5, "mapping": 5,
    "pipeline": 6,
    "adapters": 7, "node": 7,
    "replay": 8, "compiled": 8,
    "eval": 9,
    "sim": 10,
}
# Libraries that only adapters (and tooling above them) may include.
ADAPTER_ONLY = ("pcl/", "octomap/", "yaml-cpp/", "ros/", "tf2", "pybind11/", "png.h")
INCLUDE = re.compile(r'^\s*#\s*include\s*[<"]([^>"]+)[>"]', re.M)
COMMENT = re.compile(r'//[^\n]*|/\*.*?\*/', re.S)


def headers(root):
    for base in (root / "include", root / "tools" / "include"):
        if not (base / "drl").is_dir():
            continue
        # .inl files are parts of a header (included at its end), checked like headers.
        for path in sorted([*(base / "drl").rglob("*.hpp"), *(base / "drl").rglob("*.inl")]):
            yield path.relative_to(base).as_posix(), path


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parent.parent)
    errors = []
    graph = {}
    external = {}  # per header: the non-drl headers it includes itself
    uses_eigen = {}
    known = dict(headers(root))
    for name, path in known.items():
        layer = name.split("/")[1]
        if layer not in RANK:
            errors.append(f"{path}: folder '{layer}' has no layer (add it to RANK in {__file__})")
            continue
        text = path.read_text()
        graph[name] = []
        external[name] = set()
        uses_eigen[name] = "Eigen::" in COMMENT.sub("", text)
        for line_no, line in enumerate(text.splitlines(), 1):
            m = INCLUDE.match(line)
            if not m:
                continue
            target = m.group(1)
            if target.startswith("drl/"):
                graph[name].append(target)
                if target not in known:
                    errors.append(f"{path}:{line_no}: includes {target}, which does not exist")
                    continue
                tlayer = target.split("/")[1]
                if tlayer != layer and RANK.get(tlayer, 99) >= RANK[layer]:
                    kind = "up a layer" if RANK.get(tlayer, 99) > RANK[layer] else "sideways"
                    errors.append(f"{path}:{line_no}: '{layer}' includes {target}: points {kind} "
                                  f"({layer} rank {RANK[layer]}, {tlayer} rank {RANK.get(tlayer)})")
            elif target.startswith(ADAPTER_ONLY) and RANK[layer] < RANK["adapters"]:
                errors.append(f"{path}:{line_no}: '{layer}' includes <{target}>: third-party "
                              "libraries belong in adapters/")
            else:
                external[name].add(target)
    # Circles (includes of one folder among themselves are allowed, loops are not).
    state = {}

    def visit(node, stack):
        state[node] = 1
        for nxt in graph.get(node, []):
            if state.get(nxt) == 1:
                loop = stack[stack.index(nxt):] + [nxt] if nxt in stack else [node, nxt]
                errors.append("include circle: " + " -> ".join(loop))
            elif nxt not in state:
                visit(nxt, stack + [nxt])
        state[node] = 2

    for node in graph:
        if node not in state:
            visit(node, [node])
    # Eigen reached through the header's own includes, transitively.
    reach = {}

    def externals(node, seen):
        if node in reach:
            return reach[node]
        seen.add(node)
        found = set(external.get(node, ()))
        for nxt in graph.get(node, []):
            if nxt not in seen:
                found |= externals(nxt, seen)
        reach[node] = found
        return found

    for name, path in known.items():
        if uses_eigen.get(name) and not any(
                t.startswith("Eigen/") for t in externals(name, set())):
            errors.append(f"{path}: uses Eigen but includes no Eigen header (nor does any drl "
                          "header it includes)")
    for e in errors:
        print(e)
    print(f"check_layers: {len(known)} headers, {sum(map(len, graph.values()))} drl includes, "
          f"{len(errors)} problem(s)")
    return 1 if errors else 0


if __name__ == "__main__":
    sys.exit(main())
