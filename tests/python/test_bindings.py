"""The ffvo Python package against the shipped model and the ffvo CLI (ctest: python_bindings).

Environment: FFVO_BIN (the ffvo binary; ctest sets it), FFVO_SOURCE_DIR (the repository; default:
two folders up from here), PYTHONPATH at the built package (ctest: <build>/python).
The sequence is a 30-frame 448x134 synthetic drive: at the shipped model's settings (width 224,
chunk 24, overlap 12, from its blob) that is two chunks, so every run here takes about 2 s.
"""

import os
import pathlib
import subprocess
import threading
import time

import numpy as np
import pytest

import ffvo

SOURCE_DIR = pathlib.Path(os.environ.get("FFVO_SOURCE_DIR", pathlib.Path(__file__).resolve().parents[2]))
MODEL = SOURCE_DIR / "models" / "ffvo_small_int8.ffvo"
FRAMES = 30


def ffvo_bin():
    b = os.environ.get("FFVO_BIN")
    if not b or not os.access(b, os.X_OK):
        pytest.fail("set FFVO_BIN to the ffvo binary (ctest does; got %r)" % b)
    return b


@pytest.fixture(scope="session")
def sequence(tmp_path_factory):
    s = tmp_path_factory.mktemp("seq") / "S"
    subprocess.run([ffvo_bin(), "synth", "--out", str(s), "--seed", "3", "--split", "test", "--frames", str(FRAMES),
                    "--width", "448", "--height", "134", "--supersample", "1"], check=True, capture_output=True)
    return s


@pytest.fixture(scope="session")
def cli_poses(sequence, tmp_path_factory):
    """poses_kitti.txt of `ffvo run` on the sequence, as its lines."""
    d = tmp_path_factory.mktemp("cli") / "D"
    subprocess.run([ffvo_bin(), "run", str(sequence), "--model", str(MODEL), "--out", str(d), "--no-map", "--quiet",
                    "--threads", "1"], check=True, capture_output=True)
    return (d / "poses_kitti.txt").read_text().splitlines()


@pytest.fixture(scope="session")
def frames(sequence):
    """The sequence's frames decoded by ffvo.read_image (the CLI's own decoder) and its timestamps."""
    files = sorted((sequence / "image_2").glob("*.png"))
    assert len(files) == FRAMES
    times = [float(x) for x in (sequence / "times.txt").read_text().split()]
    return [ffvo.read_image(f) for f in files], times


@pytest.fixture(scope="session")
def model():
    return ffvo.Model(MODEL, threads=1)


def kitti_lines(poses):
    """The rows postopt::write_kitti writes: 3x4 of each pose, "%.17g" (round-trips a double)."""
    return [" ".join("%.17g" % v for v in p[:3, :].ravel()) for p in poses]


def push_all(pipe, frames, times, first=0, last=None):
    for i in range(first, len(frames) if last is None else last):
        pipe.push(frames[i], times[i])


def wait_for_chunks(pipe, n, timeout=300):
    got, deadline = [], time.monotonic() + timeout
    while len(got) < n:
        assert time.monotonic() < deadline, "no chunk after %d s" % timeout
        got += pipe.poll()
        time.sleep(0.02)
    return got


# ---- the same poses as `ffvo run`, bitwise

def test_pipeline_poses_equal_cli_bitwise(frames, cli_poses, tmp_path):
    imgs, times = frames
    assert imgs[0].shape == (134, 448, 3) and imgs[0].dtype == np.uint8
    seen = []
    with ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1, expected_frames=FRAMES) as pipe:
        pipe.on_chunk(lambda c: seen.append(c))
        push_all(pipe, imgs, times)
        res = pipe.finish()
        polled = pipe.poll()
        assert kitti_lines(res["poses"]) == cli_poses
        assert res["poses"].shape == (FRAMES, 4, 4) and res["poses"].dtype == np.float64
        np.testing.assert_array_equal(res["timestamps"], times)
        assert res["odometry"].shape == (FRAMES, 4, 4)
        assert [c["chunk"] for c in seen] == [c["chunk"] for c in polled] == [0, 1]
        assert [(c["begin"], c["end"]) for c in seen] == [(0, 24), (12, 30)]
        np.testing.assert_array_equal(seen[1]["frames"], np.arange(12, 30))
        assert seen[0]["poses"].shape == (24, 4, 4) and seen[1]["inlier_fraction"] > 0
        assert {"latency_s", "network_s", "rel_rmse", "flagged", "flag_reason", "final_frames"} <= set(seen[0])
        assert len(res["chunk_to_world"]) == 2
        s, R, t = res["chunk_to_world"][1]
        assert s > 0 and R.shape == (3, 3) and t.shape == (3,)
        assert res["report"]["chunks"] == 2
        assert pipe.snapshot_trajectory().shape == (FRAMES, 4, 4)
        assert pipe.finish()["poses"].tobytes() == res["poses"].tobytes()  # once; later calls return it
        cloud = pipe.fuse_map()
        n = cloud["points"].shape[0]
        assert n > 1000 and cloud["points"].shape == (n, 3) and cloud["points"].dtype == np.float32
        assert cloud["colors"].shape == (n, 3) and cloud["colors"].dtype == np.uint8
        assert cloud["confidence"].shape == (n,) and np.all(np.isfinite(cloud["points"]))


def test_online_pipeline_equals_cli(frames, cli_poses, tmp_path):
    # expected_frames=0: a live feed, the frame count unknown until finish().
    imgs, times = frames
    with ffvo.Pipeline(str(MODEL), str(tmp_path / "chunks"), threads=1) as pipe:  # str paths too
        push_all(pipe, imgs, times)
        assert kitti_lines(pipe.finish()["poses"]) == cli_poses


def test_live_loop_passes_in_lockstep(frames, cli_poses, tmp_path):
    # chunk 8 / overlap 4 on 30 frames: chunks 0..6, a mid-drive loop pass once three are in;
    # the result stays bitwise that of a run without passes.
    imgs, times = frames
    with ffvo.Pipeline(MODEL, tmp_path / "plain", threads=1, chunk=8, overlap=4) as plain, \
            ffvo.Pipeline(MODEL, tmp_path / "live", threads=1, chunk=8, overlap=4, live_loop_every=1) as live:
        seen = []
        for img, t in zip(imgs, times):
            plain.push(img, t)
            live.push(img, t)
            live.drain()
            u = live.latest_loop_update()
            if u is not None and (not seen or seen[-1] != u["chunks"]):
                seen.append(u["chunks"])
                assert u["poses"].shape[1:] == (4, 4) and u["accepted"] <= u["candidates"]
        assert seen == [3, 4, 5, 6]
        assert live.finish()["poses"].tobytes() == plain.finish()["poses"].tobytes()
    with pytest.raises(ValueError, match="live_loop_every"):
        ffvo.Pipeline(MODEL, tmp_path / "bad", live_loop_every=-1)


def test_model_run_equals_pipeline_chunk(frames, model, tmp_path):
    imgs, times = frames
    out = model.run(np.stack(imgs[:24]))
    assert model.width == 224 and model.run_defaults == {"width": 224, "chunk": 24, "overlap": 12, "conf": 0.03}
    assert out["poses"].shape == (24, 4, 4) and out["poses"].dtype == np.float64
    assert out["local_points"].shape == (24, 70, 224, 3) and out["local_points"].dtype == np.float32
    assert out["confidence"].shape == (24, 70, 224) and out["confidence"].dtype == np.float32
    assert out["pi3_poses"].shape == (24, 4, 4)
    with ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1) as pipe:
        push_all(pipe, imgs, times, last=24)
        chunk0 = wait_for_chunks(pipe, 1)[0]
    # Chunk 0 is the world gauge: the pipeline reports the network's poses unchanged.
    assert chunk0["poses"].tobytes() == out["poses"].tobytes()


def test_model_outputs_are_not_copied(frames, model):
    out = model.run(np.stack(frames[0][:2]))
    for k in ("local_points", "confidence"):
        a = out[k]
        assert not a.flags["OWNDATA"] and type(a.base).__name__ == "PyCapsule", k  # the C++ buffer itself
        assert a.flags["C_CONTIGUOUS"]


def test_model_row_and_frame_strides(frames, model):
    imgs = np.stack(frames[0][:2])
    big = np.zeros((4, 134 + 7, 448 + 5, 3), np.uint8)
    big[::2, 3:137, 2:450] = imgs
    view = big[::2, 3:137, 2:450]  # rows and frames strided, pixels packed
    assert not view.flags["C_CONTIGUOUS"]
    a, b = model.run(view), model.run(np.ascontiguousarray(view))
    assert a["poses"].tobytes() == b["poses"].tobytes()
    assert a["local_points"].tobytes() == b["local_points"].tobytes()
    # The width argument: 448 is the frames' own width (no resize), on the patch grid.
    assert model.run(imgs, width=448)["local_points"].shape == (2, 140, 448, 3)


# ---- bad input: each a clear error

def test_model_bad_input(frames, model):
    imgs = np.stack(frames[0][:2])
    with pytest.raises(TypeError, match="dtype float32, expected uint8"):
        model.run(imgs.astype(np.float32))
    with pytest.raises(TypeError, match="expected a numpy.ndarray"):
        model.run(imgs.tolist())
    with pytest.raises(ValueError, match=r"shape \(134, 448, 3\), expected \(T, H, W, 3\)"):
        model.run(imgs[0])
    with pytest.raises(ValueError, match="expected"):
        model.run(np.zeros((2, 134, 448, 4), np.uint8))
    with pytest.raises(ValueError, match="no frames"):
        model.run(imgs[:0])
    for bad in (imgs[:, :, ::2], imgs[..., ::-1], np.asfortranarray(imgs)):
        with pytest.raises(ValueError, match="not contiguous"):
            model.run(bad)
    with pytest.raises(ValueError, match="negative"):
        model.run(imgs[:, ::-1])
    with pytest.raises(ffvo.Error, match="width 100 .* multiple of the patch"):
        model.run(imgs, width=100)
    with pytest.raises(ValueError, match="pose_units"):
        model.run(imgs, pose_units="metres")


def test_missing_files(tmp_path):
    missing = tmp_path / "no_such_model.ffvo"
    with pytest.raises(ffvo.Error, match="no_such_model.ffvo"):
        ffvo.Model(missing)
    with pytest.raises(ffvo.Error, match="no_such_model.ffvo"):
        ffvo.Pipeline(missing, tmp_path / "chunks")
    with pytest.raises(ffvo.Error, match="missing.png"):
        ffvo.read_image(tmp_path / "missing.png")
    assert issubclass(ffvo.Error, RuntimeError)
    with pytest.raises(TypeError):
        ffvo.Model(42)


def test_pipeline_bad_frames_lose_nothing(frames, cli_poses, tmp_path):
    imgs, times = frames
    pipe = ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1, expected_frames=FRAMES)
    push_all(pipe, imgs, times, last=24)  # chunk 0 is now on its way through the network
    f = imgs[24]
    with pytest.raises(ffvo.Error, match="448x134"):
        pipe.push(np.ascontiguousarray(f[:100]), times[24])
    with pytest.raises(ffvo.Error, match="not after the previous"):
        pipe.push(f, times[22])
    with pytest.raises(ffvo.Error, match="not a finite"):
        pipe.push(f, float("nan"))
    with pytest.raises(TypeError, match="uint8"):
        pipe.push(f.astype(np.int16), times[24])
    with pytest.raises(ValueError, match=r"expected \(H, W, 3\) RGB or \(H, W\) grey"):
        pipe.push(np.zeros((134, 448, 4), np.uint8), times[24])
    with pytest.raises(ValueError, match="not contiguous"):
        pipe.push(f[:, ::-1], times[24])
    with pytest.raises(ValueError, match="shorter than a row"):
        pipe.push(np.broadcast_to(f[:1], f.shape), times[24])
    # None of that cost a frame or a chunk: the rest of the drive gives the CLI's poses.
    push_all(pipe, imgs, times, first=24)
    assert kitti_lines(pipe.finish()["poses"]) == cli_poses
    with pytest.raises(ffvo.Error, match="after finish"):
        pipe.push(f, times[-1] + 1)
    pipe.close()
    with pytest.raises(ffvo.Error, match="after close"):
        pipe.poll()


def test_row_strided_and_grey_frames(frames, tmp_path):
    imgs, times = frames
    padded = np.zeros((134, 460, 3), np.uint8)
    with ffvo.Pipeline(MODEL, tmp_path / "a", threads=1, loops=False) as a, \
            ffvo.Pipeline(MODEL, tmp_path / "b", threads=1, loops=False) as b:
        for i in range(FRAMES):
            padded[:, :448] = imgs[i]
            view = padded[:, :448]
            assert not view.flags["C_CONTIGUOUS"]
            a.push(view, times[i])
            b.push(imgs[i], times[i])
        assert a.finish()["poses"].tobytes() == b.finish()["poses"].tobytes()
    grey = imgs[0][:, :, 1].copy()
    with ffvo.Pipeline(MODEL, tmp_path / "g", threads=1, loops=False) as g:
        g.push(grey, 0.0)
        with pytest.raises(ffvo.Error, match="timestamp"):
            g.push(grey, 0.0)


def test_resume_keeps_committed_chunks(frames, cli_poses, tmp_path):
    imgs, times = frames
    work = tmp_path / "chunks"
    first = ffvo.Pipeline(MODEL, work, threads=1, expected_frames=FRAMES)
    push_all(first, imgs, times, last=25)
    wait_for_chunks(first, 1)
    first.close()  # interrupted after chunk 0 was committed
    with ffvo.Pipeline(MODEL, work, threads=1, expected_frames=FRAMES, resume=True) as again:
        push_all(again, imgs, times)
        res = again.finish()
        assert again.stats["chunks_resumed"] == 1 and again.stats["chunks_run"] == 1
        assert kitti_lines(res["poses"]) == cli_poses


# ---- settings, callbacks, threads

def test_settings_and_overrides(tmp_path):
    with ffvo.Pipeline(MODEL, tmp_path / "a") as p:
        s = p.settings
        assert {k: v["value"] for k, v in s.items()} == {"width": 224, "chunk": 24, "overlap": 12, "conf": 0.03}
        assert all(v["origin"] == "from the model" for v in s.values())
        assert p.settings_text.startswith("width 224 (from the model)")
    with ffvo.Pipeline(MODEL, tmp_path / "b", chunk=10, overlap=5) as p:
        assert p.settings["chunk"] == {"value": 10, "origin": "argument chunk"}
    with pytest.raises(ffvo.Error, match="overlap 9 .*chunk/2"):
        ffvo.Pipeline(MODEL, tmp_path / "c", chunk=10, overlap=9)
    with pytest.raises(ValueError, match="pose_head"):
        ffvo.Pipeline(MODEL, tmp_path / "d", pose_head="orb")


def test_callback_error_stops_pipeline(frames, tmp_path):
    imgs, times = frames

    def boom(chunk):
        raise KeyError("no chunk %d for you" % chunk["chunk"])

    with ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1) as pipe:
        pipe.on_chunk(boom)
        push_all(pipe, imgs, times)
        with pytest.raises(ffvo.Error, match="on_chunk callback raised KeyError.*no chunk 0 for you"):
            pipe.finish()
        with pytest.raises(TypeError, match="callable"):
            pipe.on_chunk(3)


def test_callback_may_poll_but_not_push(frames, tmp_path):
    imgs, times = frames
    seen = []
    with ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1) as pipe:
        def cb(chunk):
            seen.append(([c["chunk"] for c in pipe.poll()], pipe.snapshot_trajectory().shape[0]))
            with pytest.raises(ffvo.Error, match="push.*cannot be called from the on_chunk callback"):
                pipe.push(imgs[0], 1e9)
            with pytest.raises(ffvo.Error, match="close.*cannot be called from the on_chunk callback"):
                pipe.close()
            seen.append("ok")

        pipe.on_chunk(cb)
        push_all(pipe, imgs, times)
        pipe.finish()
    assert seen[0][0] == [0] and seen[1] == "ok" and seen[3] == "ok", seen


def runs_without_gil(fn):
    """True when the main thread kept running in the middle of fn() on another thread."""
    span, ticks = [], []

    def work():
        span.append(time.perf_counter())
        fn()
        span.append(time.perf_counter())

    t = threading.Thread(target=work)
    t.start()
    while t.is_alive():
        ticks.append(time.perf_counter())
        time.sleep(0.001)
    t.join()
    a, b = span
    assert b - a > 0.05, "too short to tell (%.3f s)" % (b - a)
    return any(a + 0.25 * (b - a) < x < b - 0.25 * (b - a) for x in ticks)


def test_gil_released(frames, model, tmp_path):
    imgs, times = frames
    batch = np.stack(imgs[:8])
    assert runs_without_gil(lambda: model.run(batch))
    with ffvo.Pipeline(MODEL, tmp_path / "chunks", threads=1) as pipe:
        push_all(pipe, imgs, times)
        assert runs_without_gil(pipe.finish)
