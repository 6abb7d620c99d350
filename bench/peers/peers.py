#!/usr/bin/python3
"""pcube against its peers on the same machine, in the same run: bench/PEERS.md.

For each scene (CT head face and skull, MR brain) and image size (256², 512²), alternating in
rounds: pcube (`pcube render`, all threads, its default settings: exact rays and roots),
VolPack's pre-classified shear-warp (`pcube_peer_volpack`: one thread, 8-bit densities, opacity
a step at the isovalue), and the mesh route (Flying Edges from VTK once per isovalue, then
Embree 3 with 16-ray packets on all threads: `pcube_peer_embree`). All three look along the same
direction at the same world-space window: VolPack's image spans the volume's largest extent, so
pcube's --zoom is set to match (its zoom 1 fits the bounding sphere) and Embree's pixel is the
same. Each run renders FRAMES frames; a side's figure is the median over the rounds of its runs'
medians. Images of the 512² frames go side by side to bench/peers/images/.

Needs `tools/setup.sh --peers` (libvolpack1-dev, libembree-dev, python3-vtk9, python3-numpy)
and the release build (`cmake --preset release && cmake --build --preset release`). Run with
Debian's python3:

  /usr/bin/python3 bench/peers/peers.py [--rounds 3] [--frames 7] [--data ../shared/data]
"""

import argparse
import datetime
import gzip
import json
import math
import os
import platform
import statistics
import struct
import subprocess
import sys
import tempfile
import time

ROOT = os.path.dirname(os.path.dirname(os.path.dirname(os.path.abspath(__file__))))
BIN = os.path.join(ROOT, "build", "release", "bin")
IMAGES = os.path.join(ROOT, "bench", "peers", "images")

SCENES = [  # name, file, isovalue, view direction, up
    ("CT head, face", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 40, (0, 1, 0), (0, 0, -1)),
    ("CT head, skull", "unc-cthead-paperlike/unc-cthead-paperlike.nrrd", 90, (0, 1, 0), (0, 0, -1)),
    ("MR brain", "unc-mrbrain/unc-mrbrain.nrrd", 1400, (1, 0, 0), (0, -1, 0)),
]
SIZES = [256, 512]


def fail(message):
    print("peers: " + message, file=sys.stderr)
    sys.exit(2)


def read_nrrd(path, np):
    """The samples (numpy, shape nz, ny, nx) and spacing of an attached raw or gzip NRRD."""
    data = open(path, "rb").read()
    end = data.find(b"\n\n")
    if not data.startswith(b"NRRD") or end < 0:
        fail(f"{path}: not an attached NRRD")
    fields = {}
    for line in data[:end].decode("latin-1").split("\n")[1:]:
        if line.startswith("#") or ":" not in line:
            continue
        key, value = line.split(":", 1)
        fields[key.strip()] = value.lstrip("=").strip()
    body = data[end + 2:]
    if fields.get("encoding") == "gzip":
        body = gzip.decompress(body)
    elif fields.get("encoding") != "raw":
        fail(f"{path}: encoding {fields.get('encoding')} not handled here")
    kinds = {"uint8": "u1", "uint16": "u2", "int16": "i2", "float": "f4"}
    if fields.get("type") not in kinds:
        fail(f"{path}: type {fields.get('type')} not handled here")
    order = "<" if fields.get("endian", "little") == "little" else ">"
    sizes = [int(s) for s in fields["sizes"].split()]
    spacing = [float(s) for s in fields.get("spacings", "1 1 1").split()]
    samples = np.frombuffer(body, dtype=order + kinds[fields["type"]]).reshape(sizes[::-1])
    return samples, spacing


def write_png(path, pixels, np):
    """An 8-bit RGB PNG, rows top first (VTK's PNG writer; VTK's rows start at the bottom)."""
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkIOImage import vtkPNGWriter

    h, w, _ = pixels.shape
    image = vtkImageData()
    image.SetDimensions(w, h, 1)
    rows = np.ascontiguousarray(pixels[::-1].astype(np.uint8)).reshape(-1, 3)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(rows, deep=True))
    writer = vtkPNGWriter()
    writer.SetFileName(path)
    writer.SetInputData(image)
    writer.Write()


def read_pgm(path, np):
    data = open(path, "rb").read()
    parts = data.split(maxsplit=4)
    w, h = int(parts[1]), int(parts[2])
    gray = np.frombuffer(parts[4][: w * h], dtype=np.uint8).reshape(h, w)
    return np.repeat(gray[:, :, None], 3, axis=2)


def read_png(path, np):
    """The 8-bit RGB PNGs pcube writes, rows top first (VTK's PNG reader)."""
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkIOImage import vtkPNGReader

    reader = vtkPNGReader()
    reader.SetFileName(path)
    reader.Update()
    image = reader.GetOutput()
    w, h, _ = image.GetDimensions()
    if w == 0 or h == 0:
        fail(f"{path}: not a PNG VTK can read")
    pixels = numpy_support.vtk_to_numpy(image.GetPointData().GetScalars()).reshape(h, w, -1)[:, :, :3]
    return pixels[::-1].astype(np.int32)


def run(cmd):
    result = subprocess.run(cmd, capture_output=True, text=True)
    if result.returncode != 0:
        fail(f"{' '.join(cmd)}: exit {result.returncode}: {result.stderr.strip()}")
    return result.stdout


def frames_ms(output):
    for line in output.splitlines():
        if line.startswith("frames_ms"):
            return [float(v) for v in line.split()[1:]]
    fail("no frames_ms line in: " + output)


def value(output, key):
    for line in output.splitlines():
        if line.startswith(key + " "):
            return float(line.split()[1])
    return float("nan")


def extract_mesh(samples, spacing, iso, path, np):
    """Flying Edges at iso (VTK), written as embree_frame's mesh; returns (seconds, triangles)."""
    from vtkmodules.util import numpy_support
    from vtkmodules.vtkCommonDataModel import vtkImageData
    from vtkmodules.vtkFiltersCore import vtkFlyingEdges3D

    image = vtkImageData()
    nz, ny, nx = samples.shape
    image.SetDimensions(nx, ny, nz)
    image.SetSpacing(*spacing)
    image.SetOrigin(0, 0, 0)
    image.GetPointData().SetScalars(numpy_support.numpy_to_vtk(np.ascontiguousarray(samples).ravel(), deep=True))
    edges = vtkFlyingEdges3D()
    edges.SetInputData(image)
    edges.SetValue(0, float(iso))
    edges.ComputeNormalsOff()
    edges.ComputeGradientsOff()
    edges.ComputeScalarsOff()
    start = time.perf_counter()
    edges.Update()
    seconds = time.perf_counter() - start
    mesh = edges.GetOutput()
    points = numpy_support.vtk_to_numpy(mesh.GetPoints().GetData()).astype(np.float32)
    cells = numpy_support.vtk_to_numpy(mesh.GetPolys().GetConnectivityArray()).astype(np.uint32).reshape(-1, 3)
    with open(path, "wb") as out:
        out.write(struct.pack("<ii", len(points), len(cells)))
        out.write(points.tobytes())
        out.write(cells.tobytes())
    return seconds, len(cells)


def main():
    parser = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    parser.add_argument("--rounds", type=int, default=3)
    parser.add_argument("--frames", type=int, default=7)
    parser.add_argument("--data", default=os.path.join(ROOT, "..", "shared", "data"))
    parser.add_argument("--out", default=os.path.join(ROOT, "bench", "PEERS.md"))
    args = parser.parse_args()
    if args.rounds < 1 or args.frames < 1:
        fail("--rounds and --frames must be at least 1")
    try:
        import numpy as np
        import vtkmodules  # noqa: F401
    except ImportError as e:
        fail(f"{e}: run tools/setup.sh --peers and use /usr/bin/python3")
    for program in ("pcube", "pcube_peer_volpack", "pcube_peer_embree"):
        if not os.access(os.path.join(BIN, program), os.X_OK):
            fail(f"{BIN}/{program} missing: tools/setup.sh --peers, then the release build")
    os.makedirs(IMAGES, exist_ok=True)
    cpu = next((l.split(":", 1)[1].strip() for l in open("/proc/cpuinfo") if l.startswith("model name")), platform.processor())
    rows, kernel, threads = [], "?", 0
    with tempfile.TemporaryDirectory() as tmp:
        volumes = {}
        for name, file, iso, direction, up in SCENES:
            path = os.path.join(args.data, file)
            if not os.path.exists(path):
                print(f"peers: {path} missing: {name} left out", file=sys.stderr)
                continue
            if file not in volumes:
                samples, spacing = read_nrrd(path, np)
                # VolPack classifies 8-bit densities: the samples scaled to 0..255 (exact for the
                # 8-bit head), the isovalue with them.
                scale = 255.0 / float(samples.max()) if samples.dtype != np.uint8 else 1.0
                raw = os.path.join(tmp, f"v{len(volumes)}.raw")
                np.clip(np.rint(samples.astype(np.float64) * scale), 0, 255).astype(np.uint8).tofile(raw)
                volumes[file] = (samples, spacing, scale, raw)
            samples, spacing, scale, raw = volumes[file]
            nz, ny, nx = samples.shape
            dims = (nx, ny, nz)
            extents = [n * s for n, s in zip(dims, spacing)]
            largest = max(extents)
            zoom = math.sqrt(sum(e * e for e in extents)) / largest  # pcube: zoom 1 fits the sphere
            centre = [0.5 * (n - 1) * s for n, s in zip(dims, spacing)]
            mesh = os.path.join(tmp, "mesh.bin")
            extract_s, triangles = extract_mesh(samples, spacing, iso, mesh, np)
            vec = lambda v: ",".join(str(x) for x in v)
            for size in SIZES:
                times = {"pcube": [], "volpack": [], "embree": []}
                bvh_ms = classify_ms = float("nan")
                tag = f"{name.lower().replace(',', '').replace(' ', '-')}-{size}"
                outs = {k: os.path.join(tmp, f"{tag}-{k}") for k in times}
                for _ in range(args.rounds):
                    stats = os.path.join(tmp, "stats.json")
                    run([os.path.join(BIN, "pcube"), "render", path, "--iso", str(iso), "--dir", vec(direction), "--up", vec(up),
                         "--size", str(size), "--zoom", repr(zoom), "--frames", str(args.frames), "--threads", "0",
                         "--stats", stats, "--out", outs["pcube"] + ".png"])
                    st = json.load(open(stats))
                    times["pcube"].append(statistics.median(st["frames_ms"]))
                    kernel, threads = st["kernel"], st["threads"]
                    out = run([os.path.join(BIN, "pcube_peer_volpack"), raw, *map(str, dims), *map(str, spacing), repr(iso * scale),
                               *map(str, direction), *map(str, up), str(size), str(args.frames), outs["volpack"] + ".pgm"])
                    times["volpack"].append(statistics.median(frames_ms(out)))
                    classify_ms = value(out, "classify_ms")
                    out = run([os.path.join(BIN, "pcube_peer_embree"), mesh, *map(str, centre), *map(str, direction), *map(str, up),
                               repr(largest / size), str(size), str(args.frames), outs["embree"] + ".pgm"])
                    times["embree"].append(statistics.median(frames_ms(out)))
                    bvh_ms = value(out, "bvh_ms")
                med = {k: statistics.median(v) for k, v in times.items()}
                rows.append((name, size, med, extract_s, bvh_ms, classify_ms, triangles))
                if size == max(SIZES):
                    panels = [read_png(outs["pcube"] + ".png", np), read_pgm(outs["volpack"] + ".pgm", np),
                              read_pgm(outs["embree"] + ".pgm", np)]
                    gap = np.full((size, 8, 3), 255, dtype=np.int32)
                    write_png(os.path.join(IMAGES, tag + ".png"),
                              np.concatenate([panels[0], gap, panels[1], gap, panels[2]], axis=1), np)
                print(f"{name} {size}²: pcube {med['pcube']:.1f} ms, VolPack {med['volpack']:.1f} ms, "
                      f"Flying Edges + Embree {med['embree']:.1f} ms", file=sys.stderr)
    if not rows:
        fail("no scene's data found")
    lines = [
        "# pcube and its peers",
        "",
        "Generated by `/usr/bin/python3 bench/peers/peers.py` (its docstring says what runs and how); "
        "do not edit by hand.",
        "",
        f"Run on {datetime.date.today().isoformat()}: {cpu}, {os.cpu_count()} logical CPUs; pcube kernel "
        f"`{kernel}`, {threads} threads; {args.rounds} rounds alternating the three, {args.frames} frames a run, "
        "each figure the median over the rounds of the runs' medians (ms per frame).",
        "",
        "| scene | image | pcube (all threads) | VolPack shear-warp (1 thread) | Flying Edges + Embree (all threads) | "
        "pcube / VolPack | pcube / Embree |",
        "|---|---|---|---|---|---|---|",
    ]
    for name, size, med, *_ in rows:
        lines.append(f"| {name} | {size}² | {med['pcube']:.1f} | {med['volpack']:.1f} | {med['embree']:.1f} | "
                     f"{med['pcube'] / med['volpack']:.2f} | {med['pcube'] / med['embree']:.2f} |")
    lines += ["", "Once per isovalue, before the first frame (the last round's figures):", "",
              "| scene | Flying Edges extraction | triangles | Embree BVH build | VolPack classification |",
              "|---|---|---|---|---|"]
    seen = set()
    for name, size, med, extract_s, bvh_ms, classify_ms, triangles in rows:
        if name in seen:
            continue
        seen.add(name)
        lines.append(f"| {name} | {extract_s * 1e3:.0f} ms | {triangles:,} | {bvh_ms:.0f} ms | {classify_ms:.0f} ms |")
    lines += ["", "What differs: pcube finds each pixel's first crossing of the C1 quadratic B-spline field exactly "
              "(float, its default); VolPack composites classified 8-bit voxels (opacity 1 from the isovalue on, "
              "early ray termination at 0.95) and warps an intermediate image, so its surface is the voxels' "
              "classification, not the isosurface; the mesh route intersects Flying Edges' triangles of the "
              "trilinear field, shaded flat by their geometric normals. The MR brain reaches VolPack as 8-bit "
              "(samples scaled by 255 / max, the isovalue with them).", "",
              "Images (512²; left to right: pcube, VolPack, Flying Edges + Embree):", ""]
    for name, size, *_ in rows:
        if size == max(SIZES):
            tag = f"{name.lower().replace(',', '').replace(' ', '-')}-{size}"
            lines.append(f"![{name}](peers/images/{tag}.png)")
            lines.append("")
    with open(args.out, "w") as out:
        out.write("\n".join(lines))
    print(f"wrote {args.out}", file=sys.stderr)


if __name__ == "__main__":
    main()
