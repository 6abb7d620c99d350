#!/usr/bin/env python3
"""Measures something from the hit buffers: the depth map of the skin on the CT head.

usage: PYTHONPATH=build/release/python /usr/bin/python3 tools/python/examples/depth_map.py [out.png]

frame.hit says which pixels hit the surface, frame.t how far along each ray (world units of the
largest spacing) and frame.position where, in index coordinates. Here: the depth of the surface
below the nearest point of the face, its range, and the width of the head in millimetres from
the hit positions. Without ../shared/data the built-in Marschner–Lobb volume stands in.
"""
import os
import sys

import matplotlib.pyplot as plt
import numpy as np

import pcube

head = os.path.join(os.path.dirname(__file__), "..", "..", "..", "..", "shared", "data", "unc-cthead-paperlike",
                    "unc-cthead-paperlike.nrrd")
if os.path.exists(head):
    volume, iso, view = pcube.read(head), 40, dict(dir=(0, 1, 0), up=(0, 0, -1))
else:
    print("../shared/data is missing: using the built-in ml volume")
    volume, iso, view = pcube.read("ml"), 0.5, dict(dir=(0, 1, 0), up=(0, 0, 1))
frame = pcube.Renderer(volume).render(iso, size=384, **view)

surface = frame.hit == 1  # crossings (caps, where the data's box cuts the surface, are 2 and more)
depth = np.where(surface, frame.t - frame.t[surface].min(), np.nan)
spacing = np.array(volume.spacing)
x_mm = frame.position[surface][:, 0] * spacing[0]
print(f"{surface.sum()} surface pixels; depth below the nearest point: median {np.nanmedian(depth):.1f}, "
      f"max {np.nanmax(depth):.1f}; width along x {x_mm.max() - x_mm.min():.1f} (world units)")

plt.figure(figsize=(5, 4.4))
plt.imshow(depth, cmap="viridis")
plt.colorbar(label="depth below the nearest surface point (world units)")
plt.axis("off")
plt.tight_layout()
plt.savefig(sys.argv[1] if len(sys.argv) > 1 else "depth_map.png", dpi=100)
