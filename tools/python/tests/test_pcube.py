"""pytest suite of the Python module `pcube` (run by ctest: the test `python_module`).

Needs PYTHONPATH=build/<preset>/python and PCUBE_BIN=build/<preset>/bin/pcube (ctest sets both).
"""
import json
import os
import subprocess
import threading
import time

import numpy as np
import pytest

import pcube

PCUBE_BIN = os.environ.get("PCUBE_BIN", "pcube")
EXAMPLES = os.path.join(os.path.dirname(__file__), "..", "examples")


def module_env():
    """The environment for a child python: this pcube module on its path, wherever it runs."""
    return dict(os.environ, PYTHONPATH=os.path.dirname(os.path.abspath(pcube.__file__)), MPLBACKEND="Agg")


def run_cli(*args):
    return subprocess.run([PCUBE_BIN, *args], capture_output=True, text=True)


def read_aov(path):
    """The AOV file's header keys and its 8 x W x H float32 samples, as (H, W, 8)."""
    data = open(path, "rb").read()
    head, _, body = data.partition(b"\n\n")
    keys = dict(line.split(":=", 1) for line in head.decode().splitlines() if ":=" in line)
    sizes = next(line for line in head.decode().splitlines() if line.startswith("sizes:")).split()[1:]
    w, h = int(sizes[1]), int(sizes[2])
    return keys, np.frombuffer(body, dtype="<f4").reshape(h, w, 8)


def rippled_ball(n=24):
    z, y, x = np.mgrid[0:n, 0:n, 0:n].astype(np.float32)
    c = (n - 1) / 2
    r = np.sqrt((x - c) ** 2 + (y - c) ** 2 + (z - c) ** 2)
    return (n / 3 - r + 0.8 * np.sin(1.3 * x) * np.sin(1.1 * y)).astype(np.float32)


def test_version_and_targets():
    assert pcube.__version__.count(".") == 2
    targets = pcube.targets()
    assert targets and all(set(t) == {"name", "supported"} for t in targets)


def test_volume_wraps_the_array_without_copying():
    a = rippled_ball()
    v = pcube.Volume(a, spacing=(1, 1, 2))
    assert v.array is a  # the very array, not a copy
    assert v.dims == [24, 24, 24] and v.spacing == [1, 1, 2] and v.dtype == "float32"
    read = pcube.read("ml:9")
    view = read.array
    assert view.shape == (9, 9, 9) and view.dtype == np.float32
    assert np.shares_memory(view, read.array)  # a view of pcube's own samples, made once
    # numpy's (nz, ny, nx): array[k, j, i] is voxel (i, j, k); an x ramp renders as one along x.
    ramp = np.broadcast_to(np.arange(16, dtype=np.float32), (8, 12, 16)).copy()
    f = pcube.Renderer(pcube.Volume(ramp)).render(7.5, size=32, dir=(1, 0, 0), up=(0, 0, 1))
    hit = f.hit == 1
    assert hit.sum() > 100
    assert np.allclose(f.position[hit][:, 0], 7.5, atol=1e-3)  # the plane x = 7.5


@pytest.mark.parametrize(
    "array, message",
    [
        (np.zeros((4, 4, 4), np.float64), "dtype float64 is not supported"),
        (np.zeros((4, 4, 8), np.float32)[:, :, ::2], "C-contiguous"),
        (np.zeros((0, 4, 4), np.float32), "empty"),
        (np.zeros((4, 4), np.float32), "3 dimensions"),
        (np.full((3, 3, 3), np.nan, np.float32), "NaN or infinite sample at [0, 0, 0]"),
        (np.array([[[1, np.inf]]], np.float32), "NaN or infinite sample at [0, 0, 1]"),
    ],
)
def test_bad_volumes_raise_value_error(array, message):
    with pytest.raises(ValueError, match=message.replace("[", r"\[").replace("]", r"\]")):
        pcube.Volume(array)


def test_bad_spacing_and_files():
    with pytest.raises(ValueError, match="spacing"):
        pcube.Volume(np.zeros((2, 2, 2), np.uint8), spacing=(1, 0, 1))
    with pytest.raises(OSError, match="file not found"):
        pcube.read("/nonexistent/volume.nrrd")
    with pytest.raises(ValueError, match="--dims"):
        pcube.read("x.raw", dims=(1, 2))


def test_bad_render_options_raise_the_clis_messages():
    r = pcube.Renderer(pcube.read("ml:9"))
    for options, message in [
        (dict(fov=40), "--fov: applies to --camera perspective only"),
        (dict(camera="fisheye"), "--camera: unknown camera 'fisheye'"),
        (dict(size=0), "--size"),
        (dict(roots="fast"), "--roots: unknown root finder 'fast'"),
        (dict(kernel="sse9"), "--kernel"),
        (dict(colour=1), r"colour: not an option of render\(\)"),
        (dict(filter="trilinear"), "filter: set when the Renderer is made"),
        (dict(out="x.png"), r"out: not a render\(\) option"),
        (dict(steps="x"), "--steps"),
        (dict(walk="sideways"), "--walk: unknown walk 'sideways'"),
        (dict(walk="rays", rays="quantized"), "--walk rays: the paper's quantized rays"),
    ]:
        with pytest.raises(ValueError, match=message):
            r.render(0.5, **options)
    with pytest.raises(ValueError, match="filter: unknown filter"):
        pcube.Renderer(pcube.read("ml:9"), filter="cubic")
    with pytest.raises(ValueError, match="--prefilter: applies to the quadratic filter only"):
        pcube.Renderer(pcube.read("ml:9"), filter="trilinear", prefilter=True)


CASES = [
    ("ml:33", 0.5, dict(size=(80, 64), dir=(0.3, 1, 0.2), threads=2, depth_cue=0.8)),
    ("ml:33", 0.5, dict(size=(64, 48), camera="perspective", dir=(1, 2, -1), fov=40, clip_planes=[(1, 0.5, 0, -14)], roots="sampled")),
    ("blocks:40", 100, dict(size=48, camera="perspective", eye=(20, 20, 20), dir=(1, 0.2, 0.3), fov=90, near=1, leaf=4, tile=16)),
    ("ml:33", 0.5, dict(size=72, walk="rays", leaf=4, azimuth=30)),
]


@pytest.mark.parametrize("volume, iso, options", CASES)
def test_frames_are_bitwise_those_of_pcube_render(tmp_path, volume, iso, options):
    frame = pcube.Renderer(pcube.read(volume)).render(iso, **options)
    args = ["render", volume, "--iso", repr(iso), "--out", str(tmp_path / "f.png"), "--aov", str(tmp_path / "f.nrrd"),
            "--stats", str(tmp_path / "f.json")]
    for key, value in options.items():
        if key == "clip_planes":
            for plane in value:
                args += ["--clip-plane", ",".join(map(repr, plane))]
            continue
        text = "x".join(map(str, value)) if key == "size" and isinstance(value, tuple) else \
            ",".join(map(repr, value)) if isinstance(value, tuple) else str(value)
        args += ["--" + key.replace("_", "-"), text]
    cli = run_cli(*args)
    assert cli.returncode == 0, cli.stderr
    assert frame.png() == (tmp_path / "f.png").read_bytes()  # the same image, byte for byte
    _, aov = read_aov(tmp_path / "f.nrrd")
    hit = frame.hit != 0
    assert np.array_equal(aov[..., 0] != 0, hit)
    assert np.array_equal(aov[..., 1][hit], frame.t[hit])
    assert np.array_equal(aov[..., 2:5][hit], frame.position[hit])
    assert np.array_equal(aov[..., 5:8][hit], frame.normal[hit])
    stats = json.loads((tmp_path / "f.json").read_text())
    assert set(frame.stats) == set(stats)
    for key in ("relevant_rays", "ray_cube_pairs", "work"):
        assert frame.stats[key] == stats[key]
    for key, value in stats["options"].items():
        if key not in ("frames", "iso_source"):
            assert frame.stats["options"][key] == value, key


def test_numpy_volume_renders_as_the_same_samples_from_a_raw_file(tmp_path):
    a = rippled_ball(20)
    a.tofile(tmp_path / "ball.raw")
    frame = pcube.Renderer(pcube.Volume(a, spacing=(1, 1, 1.5))).render(0.0, size=64, dir=(0.3, 1, 0.45))
    cli = run_cli("render", str(tmp_path / "ball.raw"), "--dims", "20,20,20", "--type", "float32", "--spacing", "1,1,1.5",
                  "--iso", "0", "--size", "64", "--dir", "0.3,1,0.45", "--out", str(tmp_path / "b.png"))
    assert cli.returncode == 0, cli.stderr
    assert frame.png() == (tmp_path / "b.png").read_bytes()


def test_frame_arrays_view_the_frame_and_outlive_the_renderer():
    r = pcube.Renderer(pcube.read("ml:17"))
    f = r.render(0.5, size=(40, 30))
    image, t, hit = f.image, f.t, f.hit
    assert image.shape == (30, 40, 3) and image.dtype == np.uint8
    assert f.position.shape == (30, 40, 3) and f.normal.dtype == np.float32 and t.dtype == np.float32
    assert np.shares_memory(f.image, image)  # views of one buffer, not copies
    assert (t[hit == 0] == 0).all()
    del r, f
    assert image.sum() > 0 and (t[hit != 0] > 0).all()  # still valid


def test_the_gil_is_released_and_two_renderers_render_at_once():
    volumes = [pcube.read("ml:64"), pcube.read("sphere:48")]
    expect = [pcube.Renderer(v).render(0.5, size=256, threads=1).png() for v in volumes]
    results = [None, None]

    def render(i):
        results[i] = pcube.Renderer(volumes[i]).render(0.5, size=256, threads=1).png()

    threads = [threading.Thread(target=render, args=(i,)) for i in range(2)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert results == expect
    # While one thread renders, another runs Python: it could not with the GIL held. The
    # counter stamps its ticks; some must fall well inside the frame.
    r = pcube.Renderer(volumes[0])
    done = threading.Event()
    stamps = []

    def count():
        while not done.is_set():
            stamps.append(time.perf_counter())
            for _ in range(200):
                pass

    counter = threading.Thread(target=count)
    counter.start()
    time.sleep(0.02)
    for size in (768, 1536, 3072):  # a frame long enough to tell on a fast machine too
        t0 = time.perf_counter()
        f = r.render(0.5, size=size, threads=1)
        t1 = time.perf_counter()
        frame_s = f.stats["frames_ms"][0] / 1000
        if frame_s > 0.03:
            break
    done.set()
    counter.join()
    assert frame_s > 0.03, "the frame is too short to tell"
    # Within the frame itself: the call may hand the GIL over for a switch interval (5 ms) at its
    # start and after it returns (before t1), but a frame that held it would leave no tick here.
    inside = [s for s in stamps if t0 + 0.012 < s < t0 + frame_s - 0.002]
    assert len(inside) > 10, (len(inside), t1 - t0, frame_s)
    assert f.stats["relevant_rays"] > 0


def test_verify_returns_the_clis_figures():
    d = pcube.verify(pcube.read("ml:21"), 0.5, size=48, kernel="auto")
    assert d["pass"] is True
    assert d["against"] == "scalar" and d["kernel"].startswith("simd")
    assert d["reference_hits"] > 100 and d["coverage_differs"] == 0
    assert d["position_p99"] < 1e-4
    with pytest.raises(ValueError, match="against"):
        pcube.verify(pcube.read("ml:9"), 0.5, against="nope")


@pytest.mark.parametrize("script", ["isovalues.py", "depth_map.py"])
def test_examples_run_as_written(tmp_path, script):
    r = subprocess.run(["/usr/bin/python3", os.path.join(EXAMPLES, script), str(tmp_path / "out.png")], capture_output=True,
                       text=True, env=module_env(), cwd=tmp_path)
    assert r.returncode == 0, r.stderr
    assert (tmp_path / "out.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"


def test_the_readme_example_works_as_written(tmp_path):
    readme = open(os.path.join(os.path.dirname(__file__), "..", "..", "..", "README.md")).read()
    code = readme.split("## Python\n\n```python\n", 1)[1].split("```", 1)[0]
    assert len(code.strip().splitlines()) == 5
    r = subprocess.run(["/usr/bin/python3", "-c", code], capture_output=True, text=True, cwd=tmp_path, env=module_env())
    assert r.returncode == 0, r.stderr
    png = (tmp_path / "sphere.png").read_bytes()
    assert png[:8] == b"\x89PNG\r\n\x1a\n" and len(png) > 2000


def test_prefilter_and_trilinear_renderers_match_the_cli(tmp_path):
    for kwargs, flags in [(dict(prefilter=True), ["--prefilter"]), (dict(filter="trilinear"), ["--filter", "trilinear"])]:
        frame = pcube.Renderer(pcube.read("ml:21"), **kwargs).render(0.5, size=48, dir=(1, 0.4, 0.2))
        cli = run_cli("render", "ml:21", "--iso", "0.5", "--size", "48", "--dir", "1,0.4,0.2", *flags, "--out", str(tmp_path / "p.png"))
        assert cli.returncode == 0, cli.stderr
        assert frame.png() == (tmp_path / "p.png").read_bytes(), flags
        assert frame.stats["options"]["prefilter"] == ("--prefilter" in flags)
        assert frame.stats["options"]["filter"] == ("trilinear" if "trilinear" in flags else "quadratic")
