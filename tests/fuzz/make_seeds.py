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


# NIfTI-1 single files: a 348-byte header, 4 bytes of extension flags, the samples.
def nifti(dims, datatype, bitpix, samples, slope=0.0, inter=0.0, pixdim=(1.0, 0.5, 0.75, 2.0)):
    dim = [len(dims)] + list(dims) + [1] * (7 - len(dims))
    header = struct.pack("<i10s18sihsB", 348, b"", b"", 0, 0, b"r", 0)
    header += struct.pack("<8h", *dim) + struct.pack("<3f", 0, 0, 0) + struct.pack("<hhhh", 0, datatype, bitpix, 0)
    header += struct.pack("<8f", *(list(pixdim) + [1.0] * (8 - len(pixdim)))) + struct.pack("<fff", 352.0, slope, inter)
    header += struct.pack("<hbbffffii", 0, 0, 0, 0, 0, 0, 0, 0, 0) + b"\0" * 80 + b"\0" * 24
    header += struct.pack("<hh", 1, 1) + struct.pack("<6f", 0, 0, 0, 0, 0, 0)  # qform/sform codes, quaternion
    header += struct.pack("<12f", 1, 0, 0, 0, 0, 1, 0, 0, 0, 0, 1, 0) + b"\0" * 16 + b"n+1\0"
    assert len(header) == 348, len(header)
    return header + b"\0\0\0\0" + samples


write("nifti", "u8", nifti([2, 2, 2], 2, 8, u8))
write("nifti", "int16-scaled-4d", nifti([2, 2, 2, 2], 4, 16, struct.pack("<16h", *range(-8, 8)), 2.0, -1.0))
write("nifti", "float32", nifti([2, 2, 2], 16, 32, f32))
write("nifti", "float64", nifti([2, 2, 2], 64, 64, struct.pack("<8d", *range(8))))
write("nifti", "gzip-u16", gz(nifti([2, 2, 2], 512, 16, u16le)))


# DICOM slices (explicit VR little endian), the files of one series split by "@@file@@" lines.
def element(group, elem, vr, value):
    if isinstance(value, str):
        value = value.encode()
        value += (b"\0" if vr == b"UI" else b" ") * (len(value) % 2)
    if vr in (b"OB", b"OW", b"SQ", b"UN", b"UT"):
        return struct.pack("<HH2sHI", group, elem, vr, 0, len(value)) + value
    return struct.pack("<HH2sH", group, elem, vr, len(value)) + value


def dicom_slice(series, k, rows=3, cols=4, syntax="1.2.840.10008.1.2.1", slope="1", intercept="-1024"):
    sop = "1.2.840.10008.5.1.4.1.1.2"
    instance = series + "." + str(k + 1)
    meta = element(2, 1, b"OB", b"\0\1") + element(2, 2, b"UI", sop) + element(2, 3, b"UI", instance)
    meta += element(2, 0x10, b"UI", syntax) + element(2, 0x12, b"UI", "1.2.3.4")
    meta = element(2, 0, b"UL", struct.pack("<I", len(meta))) + meta
    us = lambda v: struct.pack("<H", v)
    pixels = struct.pack("<%dH" % (rows * cols), *[(1000 + 37 * i + 401 * k) % 65536 for i in range(rows * cols)])
    ds = element(8, 0x16, b"UI", sop) + element(8, 0x18, b"UI", instance) + element(8, 0x60, b"CS", "CT")
    ds += element(0x20, 0xD, b"UI", "1.2.3.9") + element(0x20, 0xE, b"UI", series)
    ds += element(0x20, 0x32, b"DS", "-10\\20\\%g" % (5 - 1.5 * k)) + element(0x20, 0x37, b"DS", "1\\0\\0\\0\\1\\0")
    ds += element(0x28, 2, b"US", us(1)) + element(0x28, 4, b"CS", "MONOCHROME2") + element(0x28, 0x10, b"US", us(rows))
    ds += element(0x28, 0x11, b"US", us(cols)) + element(0x28, 0x30, b"DS", "0.8\\0.7")
    ds += element(0x28, 0x100, b"US", us(16)) + element(0x28, 0x101, b"US", us(16)) + element(0x28, 0x102, b"US", us(15))
    ds += element(0x28, 0x103, b"US", us(0)) + element(0x28, 0x1052, b"DS", intercept) + element(0x28, 0x1053, b"DS", slope)
    ds += element(0x7FE0, 0x10, b"OW", pixels)
    return b"\0" * 128 + b"DICM" + meta + ds


F = b"\n@@file@@\n"
write("dicom", "series-3", F.join(dicom_slice("1.2.3.9.1", k) for k in (2, 0, 1)))
write("dicom", "series-scaled", F.join(dicom_slice("1.2.3.9.2", k, slope="0.5", intercept="3") for k in range(4)))
write("dicom", "two-series", F.join([dicom_slice("1.2.3.9.3", k) for k in range(3)] + [dicom_slice("1.2.3.9.4", 0)]))
write("dicom", "one-slice", dicom_slice("1.2.3.9.5", 0))
write("dicom", "gap", F.join(dicom_slice("1.2.3.9.6", k) for k in (0, 1, 3)))



def encapsulated(slice_bytes, fragment):
    """The slice with its pixel data as one encapsulated fragment (a compressed syntax's layout)."""
    at = slice_bytes.rfind(struct.pack("<HH", 0x7FE0, 0x10))
    return (slice_bytes[:at] + struct.pack("<HH2sHI", 0x7FE0, 0x10, b"OB", 0, 0xFFFFFFFF) +
            struct.pack("<HHI", 0xFFFE, 0xE000, 0) + struct.pack("<HHI", 0xFFFE, 0xE000, len(fragment)) + fragment +
            struct.pack("<HHI", 0xFFFE, 0xE0DD, 0))


# MPEG-2 video as the transfer syntax: no decoder in GDCM (scan_formats_test.cc reads this seed).
write("dicom", "mpeg2", F.join(encapsulated(dicom_slice("1.2.3.9.7", k, syntax="1.2.840.10008.1.2.4.100"), b"\x11" * 24)
                               for k in range(3)))
