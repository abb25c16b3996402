#!/usr/bin/env python3
"""The layers test: every #include in src/ points down.

Usage: check_layers.py SRC_DIR LAYERS

LAYERS is written by CMake from the subsystem libraries (vkdemo_subsystem in CMakeLists.txt): one
"folder:below1,below2" entry per line, the folders a subsystem's library links PUBLIC. A file may
include its own folder's headers, the shared GLSL/C++ headers in shaders/ and any folder that its
folder links, directly or through others. Inside a folder, the modules (a .h with its .cpp) must
not include each other in a cycle (NAME_internal.h is NAME's private header, part of its module).
src/cli/main.cpp is the folder "main". Prints one line per
violation and exits 1 if there is any.
"""
import os
import re
import sys

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.M)


def folder_of(rel):
    return "main" if rel == "cli/main.cpp" else os.path.dirname(rel)


def module_of(rel):
    module = os.path.splitext(rel)[0]
    return module[: -len("_internal")] if module.endswith("_internal") else module


def main():
    src, layers_file = sys.argv[1], sys.argv[2]
    direct = {}
    for line in open(layers_file):
        line = line.strip()
        if line:
            folder, _, below = line.partition(":")
            direct[folder] = [b for b in below.split(",") if b]

    def reachable(folder):
        seen, stack = set(), list(direct.get(folder, []))
        while stack:
            f = stack.pop()
            if f not in seen:
                seen.add(f)
                stack.extend(direct.get(f, []))
        return seen

    problems = []
    edges = {}  # module -> modules of the same folder it includes
    for root, _, files in os.walk(src):
        for name in sorted(files):
            if not name.endswith((".h", ".cpp")):
                continue
            rel = os.path.relpath(os.path.join(root, name), src)
            folder = folder_of(rel)
            if folder not in direct:
                problems.append(f"src/{rel}: its folder {folder} is no subsystem library (CMakeLists.txt)")
                continue
            allowed = reachable(folder)
            module = module_of(rel)
            for target in INCLUDE.findall(open(os.path.join(root, name), encoding="utf-8").read()):
                if "/" not in target:
                    continue  # shaders/shared.h, shaders/heights.h: shared by every layer
                target_folder = folder_of(target)
                if target_folder == folder:
                    if module_of(target) != module:
                        edges.setdefault(module, set()).add(module_of(target))
                elif target_folder not in allowed:
                    problems.append(f"src/{rel}: includes {target}, but {folder} does not link {target_folder}"
                                    f" (it links {', '.join(sorted(allowed)) or 'nothing'})")

    # Cycles inside a folder: depth-first search, reporting each cycle once.
    state, reported = {}, set()

    def visit(m, path):
        state[m] = "open"
        for n in sorted(edges.get(m, ())):
            if state.get(n) == "open":
                cycle = path[path.index(n):] + [n]
                key = frozenset(cycle)
                if key not in reported:
                    reported.add(key)
                    problems.append("include cycle: " + " -> ".join(cycle))
            elif n not in state:
                visit(n, path + [n])
        state[m] = "done"

    for m in sorted(edges):
        if m not in state:
            visit(m, [m])

    for p in problems:
        print(p)
    if problems:
        return 1
    print(f"layers: {len(direct)} folders, every include points down")
    return 0


if __name__ == "__main__":
    sys.exit(main())
