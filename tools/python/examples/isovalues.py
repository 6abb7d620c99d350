#!/usr/bin/env python3
"""Renders one numpy volume at several isovalues into a matplotlib figure.

usage: PYTHONPATH=build/release/python /usr/bin/python3 tools/python/examples/isovalues.py [out.png]

The volume is computed with numpy (any array of uint8, uint16, int16 or float32 works the same:
from pydicom, nibabel, h5py or a simulation); one Renderer builds its octree once and renders
every isovalue from it.
"""
import sys

import matplotlib.pyplot as plt
import numpy as np

import pcube

# Two interpenetrating blobs on a 96³ grid, numpy's (z, y, x) order.
z, y, x = np.mgrid[0:96, 0:96, 0:96].astype(np.float32) / 95
field = np.exp(-((x - 0.4) ** 2 + (y - 0.5) ** 2 + (z - 0.5) ** 2) / 0.03) + \
    0.8 * np.exp(-((x - 0.65) ** 2 + (y - 0.45) ** 2 + (z - 0.55) ** 2) / 0.02)
volume = pcube.Volume(field.astype(np.float32))
renderer = pcube.Renderer(volume)

isovalues = [0.2, 0.4, 0.6, 0.8]
fig, axes = plt.subplots(1, len(isovalues), figsize=(3 * len(isovalues), 3.2))
for ax, iso in zip(axes, isovalues):
    frame = renderer.render(iso, size=256, dir=(0.4, 1, -0.3), up=(0, 0, 1), zoom=1.8)
    ax.imshow(frame.image)
    ax.set_title(f"iso {iso}: {frame.stats['relevant_rays']} px, {frame.stats['median_ms']:.0f} ms")
    ax.axis("off")
fig.tight_layout()
fig.savefig(sys.argv[1] if len(sys.argv) > 1 else "isovalues.png", dpi=100)
