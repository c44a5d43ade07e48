#!/usr/bin/env python3
"""Fails when a file under host/ includes a folder above its own layer, or a kernel file
includes anything but a header of host/shared/ or another kernel file.

The layers, lowest first; a folder may include its own files and those of lower layers only,
not those of a folder beside it on the same layer. Names without a folder ("embedded_sources.h")
are generated into the build folder and may be included from anywhere.
"""
import pathlib
import re
import sys

LAYERS = [
    ["util", "image_io"],        # parallel_for, clocks, numbers, memory budget, InputError;
                                 # image files (the module loaded at first use)
    ["shared"],                  # headers compiled by both C++ and OpenCL C
    ["geometry"],                # polygon areas, normals, fan triangles
    ["scene"],                   # OBJ/MTL/JSON readers and the Scene they make
    ["mesh", "cl"],              # elements and hierarchies; the OpenCL runtime
    ["formfactor", "visibility"],  # element form factors; BVH and occlusion rays
    ["solve"],                   # the solvers, CPU and OpenCL
    ["output"],                  # images, element tables, reports
    ["live"],                    # radiosity serve: the resident session and its HTTP server
    ["app"],                     # the `radiosity` command
]
# Inside solve/, neither backend includes the other: both build on solve/ itself.
SIBLINGS = [("solve/cpu", "solve/opencl")]

INCLUDE = re.compile(r'^\s*#\s*include\s+"([^"]+)"', re.MULTILINE)


def layer_of(folder):
    for index, names in enumerate(LAYERS):
        if folder in names:
            return index
    return None


def problems(root):
    host = root / "host"
    found = []
    for path in sorted(host.rglob("*")):
        if path.suffix not in (".h", ".cpp"):
            continue
        relative = path.relative_to(host).as_posix()
        folder = relative.split("/")[0]
        own = layer_of(folder)
        if own is None:
            found.append(f"host/{relative}: folder '{folder}' is in no layer of {__file__}")
            continue
        for included in INCLUDE.findall(path.read_text(encoding="utf-8")):
            if "/" not in included:
                continue
            target = included.split("/")[0]
            theirs = layer_of(target)
            if target == folder:
                for a, b in SIBLINGS:
                    if (relative.startswith(a + "/") and included.startswith(b + "/")) or (
                            relative.startswith(b + "/") and included.startswith(a + "/")):
                        found.append(f"host/{relative}: includes {included} beside it")
            elif theirs is None:
                found.append(f"host/{relative}: includes {included}, in no layer")
            elif theirs >= own:
                where = "above" if theirs > own else "beside"
                found.append(f"host/{relative}: includes {included}, a layer {where} {folder}/")
    kernels = root / "kernels"
    for path in sorted(kernels.glob("*.cl")):
        for included in INCLUDE.findall(path.read_text(encoding="utf-8")):
            shared = included.startswith("shared/") and (host / included).is_file()
            kernel_file = "/" not in included and (kernels / included).is_file()
            if not (shared or kernel_file):
                found.append(f"kernels/{path.name}: includes {included}; kernels see "
                             "host/shared/ and kernels/ only")
    return found


def main():
    root = pathlib.Path(sys.argv[1] if len(sys.argv) > 1 else pathlib.Path(__file__).parents[1])
    found = problems(root)
    for line in found:
        print(line, file=sys.stderr)
    if found:
        print(f"{len(found)} include(s) against the layers (lowest first): " +
              " < ".join("/".join(names) for names in LAYERS), file=sys.stderr)
        return 1
    return 0


if __name__ == "__main__":
    sys.exit(main())
