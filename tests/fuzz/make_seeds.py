#!/usr/bin/env python3
"""Writes the hand-made seed inputs of the fuzz corpus (tests/fuzz/corpus/<target>/seed-*).

The fuzzers grow the corpus from these; `libFuzzer -merge=1` keeps it small (README "Fuzzing").
Seeds cover every feature each reader accepts, so that mutations start from valid files.
Standard library only: runs on any python3.
"""
import os
import struct
import zlib

HERE = os.path.dirname(os.path.abspath(__file__))


def write(target, name, data):
    folder = os.path.join(HERE, "corpus", target)
    os.makedirs(folder, exist_ok=True)
    with open(os.path.join(folder, "seed-" + name), "wb") as f:
        f.write(data)


def gz(data):
    c = zlib.compressobj(9, zlib.DEFLATED, 31)  # gzip wrapper
    return c.compress(data) + c.flush()


u8 = bytes(range(0, 64, 8))                       # 2x2x2 uint8
u16le = struct.pack("<8H", *range(0, 8000, 1000))
u16be = struct.pack(">8H", *range(0, 8000, 1000))
f32 = struct.pack("<8f", 0.0, 0.5, 1.0, -1.0, 2.5, 3.0, 0.25, 7.0)
D = b"\n@@data@@\n"

# NRRD
nrrd = lambda fields: b"NRRD0004\n" + b"".join(f.encode() + b"\n" for f in fields) + b"\n"
base = ["type: uchar", "dimension: 3", "sizes: 2 2 2"]
write("nrrd", "raw-u8", nrrd(base + ["encoding: raw"]) + u8)
write("nrrd", "raw-u16-big", nrrd(["type: ushort", "dimension: 3", "sizes: 2 2 2", "endian: big", "encoding: raw"]) + u16be)
write("nrrd", "gzip-u16", nrrd(["type: uint16", "dimension: 3", "sizes: 2 2 2", "endian: little", "encoding: gzip",
                                 "spacings: 1 1 2.5"]) + gz(u16le))
write("nrrd", "ascii-float", nrrd(["type: float", "dimension: 3", "sizes: 2 2 2", "encoding: ascii"]) +
      b"0 0.5 1 -1\n2.5 3 0.25 7\n")
write("nrrd", "space-directions", nrrd(["type: short", "dimension: 3", "sizes: 2 2 2", "endian: little",
                                        "space: left-posterior-superior",
                                        "space directions: (0.5,0,0) (0,0.5,0) (0,0,1.25)", "encoding: raw",
                                        "# a comment", "key:=value"]) + u16le)
write("nrrd", "detached", b"NRRD0005\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\ndata file: d.raw\n" + D + u8)
write("nrrd", "byte-skip", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nbyte skip: -1\n"
      b"data file: d.raw\n" + D + b"junkjunk" + u8)
write("nrrd", "line-skip", b"NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\nline skip: 1\n"
      b"data file: d.raw\n" + D + b"comment line\n" + u8)

# MetaImage
def mhd(fields, tail=b""):
    return b"".join(f.encode() + b"\n" for f in fields) + tail

common = ["ObjectType = Image", "NDims = 3", "DimSize = 2 2 2", "ElementSpacing = 1 1 1.5"]
write("metaimage", "local-u8", mhd(common + ["ElementType = MET_UCHAR", "ElementDataFile = LOCAL"], u8))
write("metaimage", "local-u16-msb", mhd(common + ["ElementByteOrderMSB = True", "ElementType = MET_USHORT",
                                                  "ElementDataFile = LOCAL"], u16be))
z = zlib.compress(f32)
write("metaimage", "zlib-float", mhd(common + ["CompressedData = True", "CompressedDataSize = %d" % len(z),
                                               "ElementType = MET_FLOAT", "ElementDataFile = LOCAL"], z))
write("metaimage", "detached-short", mhd(common + ["BinaryData = True", "ElementType = MET_SHORT",
                                                   "ElementDataFile = d.raw"]) + D + u16le)
write("metaimage", "headersize", mhd(common + ["HeaderSize = -1", "ElementType = MET_UCHAR",
                                               "ElementDataFile = d.raw"]) + D + b"xxxx" + u8)

# raw: 8 layout bytes (sizes-1 mod 64, type, endian, spacing) then the samples
write("raw", "u8", bytes([1, 1, 1, 0, 0, 0, 0, 0]) + u8)
write("raw", "u16-big", bytes([1, 1, 1, 1, 1, 16, 16, 32]) + u16be)
write("raw", "float", bytes([1, 1, 1, 3, 0, 0, 0, 0]) + f32)

# command line: one argument per line
args = lambda *a: "\n".join(a).encode()
write("command_line", "render", args("render", "ml:9", "--size", "32x24", "--steps", "8", "--threads", "1"))
write("command_line", "render-all", args("render", "blocks:8", "--iso", "90", "--dir", "1,0.5,0.2", "--up", "0,0,1",
                                         "--azimuth", "30", "--elevation", "10", "--zoom", "1.5", "--filter",
                                         "trilinear", "--rays", "quantized", "--precision", "double", "--crossing",
                                         "polynomial", "--roots", "exact", "--subdivisions", "32", "--ray-table", "16",
                                         "--kernel", "scalar", "--tile", "16", "--leaf", "4", "--frames", "2",
                                         "--no-cull-inside", "--no-occlusion", "--light", "0,0,1", "--material",
                                         "1,0.5,0", "--background", "0,0,0", "--depth-cue", "0.3"))
write("command_line", "verify", args("verify", "sphere:8", "--kernel", "auto", "--against", "scalar", "--prefilter"))
write("command_line", "info", args("info", "ml:5", "--targets"))
write("command_line", "raw", args("info", "v.raw", "--dims", "4,4,4", "--type", "uint16", "--endian", "big",
                                  "--spacing", "1,1,2", "--allow-outside-data"))
write("command_line", "bad", args("render", "--size", "0", "--iso", "nan", "--out", "x.png", "--aov", "x.png"))


# render (fuzz_render.cc): dims, flags, spacings, samples, isovalue, options. Each flag byte
# picks type (bits 0-1), trilinear (4), exact roots (8), quantized rays (16), double (32),
# scalar kernel (64), prefilter (128).
def render_seed(name, dims, flags, spacing_bytes, samples, iso, tail=bytes([7, 2, 2, 64, 8])):
    body = bytes(dims) + bytes([flags]) + bytes(spacing_bytes)
    for v in samples:
        body += struct.pack(">f", v) if flags % 4 == 3 else struct.pack(">H", int(v) & 0xFFFF)
    write("render", name, body + struct.pack(">f", iso) + tail)

n = 4 * 4 * 4
ramp = [float(i) for i in range(n)]
render_seed("float-ramp", [3, 3, 3], 3, [128, 128, 128], ramp, 20.5)
render_seed("float-huge", [2, 2, 2], 3, [128, 128, 128], [3e38 if i % 3 else -3e38 for i in range(27)], 0.0)
render_seed("float-huge-double", [2, 2, 2], 3 | 32, [128, 128, 128], [3e38 if i % 3 else -3e38 for i in range(27)], 0.0)
render_seed("float-centre", [2, 2, 2], 3 | 4, [128, 128, 128], [3e38 if i == 13 else 0.0 for i in range(27)], 1.5e38)
render_seed("float-prefilter", [3, 3, 3], 3 | 128 | 64, [128, 128, 128], [2e38] * n, 1e38)
render_seed("float-tiny", [1, 1, 1], 3, [128, 128, 128], [0.0, 1e-35, 0.0, 1e-35, 1e-35, 0.0, 1e-35, 0.0], 5e-36)
render_seed("u16-exact-quantized", [3, 3, 3], 1 | 8 | 16, [128, 128, 128], [(i * 997) % 65536 for i in range(n)], 30000.0)
render_seed("u8-spacing-huge", [3, 3, 3], 0, [255, 255, 255], [(i * 37) % 256 for i in range(n)], 100.0)
render_seed("u8-spacing-ratio", [3, 3, 3], 0, [1, 128, 255], [(i * 37) % 256 for i in range(n)], 100.0)
render_seed("int16-iso-far", [3, 3, 3], 2 | 8, [128, 130, 126], [(i * 4099) % 65536 for i in range(n)], 1e30)
render_seed("float-iso-below", [3, 3, 3], 3 | 8 | 32, [128, 128, 128], ramp, -1e30)
