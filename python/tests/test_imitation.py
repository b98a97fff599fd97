"""mobimo.imitation: the readers against `mobimo mocap info`, a shared recording imitated from
Python equal to `mobimo imitate --json` (every number but the timings), the frame-by-frame
pipeline equal to the whole-file call, every emitted pose statically stable by the core check,
and a live MXTP stream from `mobimo mxtp send`."""
import subprocess

import numpy as np
import pytest

import mobimo
from conftest import CLI, NAO, SOURCE, cli_json, shared_file

FRAMES = 250


# What the CLI adds from a second run of the same file (the cost of the joint speed limit) and
# the flag saying whether the limit was on: not part of one pipeline's summary.
CLI_EXTRAS = {"joint_speed_limit", "without_joint_speed_limit"}


def deterministic(summary):
    """The summary without wall/CPU timings (the only fields that differ between runs)."""
    return {k: v for k, v in summary.items() if not k.endswith("_ms") and k not in CLI_EXTRAS}


@pytest.mark.parametrize("name", ["mocap/test_mocap.mvnx", "mocap/test_mocap.bvh"])
def test_reader_agrees_with_mocap_info(name):
    path = shared_file(name)
    info = cli_json("mocap", "info", path)
    recording = mobimo.imitation.Recording(path)
    meta = recording.metadata
    assert meta.format == info["format"]
    assert meta.frame_rate == pytest.approx(info["rate_hz"])
    assert len(meta.segment_names) == info["segments"]
    frames = list(recording)
    assert len(frames) == info["frames"]
    first = frames[0]
    assert first.positions.shape == (info["segments"], 3)
    np.testing.assert_allclose(np.linalg.norm(first.orientations, axis=1), 1.0, atol=1e-6)
    assert recording.next() is None  # at the end


def test_bad_recordings_raise_mocap_error():
    with pytest.raises(mobimo.MocapError, match="/nonexistent.mvnx"):
        mobimo.imitation.Recording("/nonexistent.mvnx")
    with pytest.raises(ValueError, match="variant"):
        mobimo.imitation.Pipeline(NAO, variant="best")


@pytest.mark.parametrize("variant,flag", [("improved", None), ("faithful", "--faithful")])
def test_imitating_a_shared_recording_equals_the_cli(variant, flag):
    path = shared_file("mocap/test_mocap.mvnx")
    pipeline = mobimo.imitation.Pipeline(NAO, variant=variant)
    run = pipeline.imitate_file(path, frames=FRAMES)
    args = ["imitate", path, "--frames", str(FRAMES)] + ([flag] if flag else [])
    assert deterministic(run.summary) == deterministic(cli_json(*args))
    frames = run.summary["frames"]
    assert 0 < frames <= FRAMES
    assert run.q.shape == (frames, len(pipeline.variable_names)) and len(run.frames) == frames


def test_frame_by_frame_equals_the_whole_file_and_every_pose_is_stable(nao):
    path = shared_file("mocap/test_mocap.bvh")
    whole = mobimo.imitation.Pipeline(NAO).imitate_file(path, frames=120)
    pipeline = mobimo.imitation.Pipeline(NAO)
    recording = mobimo.imitation.Recording(path)
    reference = None if any(f.type == "rest" for f in recording.metadata.calibration) else recording.next()
    pipeline.start(recording.metadata, reference)
    frames = ([reference] if reference is not None else []) + [f for _, f in zip(range(120), recording)]
    rows = []
    for frame in frames[:120]:
        result = pipeline.process(frame)
        assert result.robot_support in ("double", "left", "right")
        rows.append(pipeline.configuration)
    np.testing.assert_array_equal(np.array(rows), whole.q)
    assert whole.summary["unstable_frames"] == 0
    for q, result in zip(whole.q, whole.frames):
        soles = {"double": [], "left": ["l_sole"], "right": ["r_sole"]}[result.robot_support]
        assert nao.static_stability(q, soles, margin=0.0).stable


def test_a_live_stream_is_imitated():
    path = shared_file("mocap/test_mocap.mvnx")
    receiver = mobimo.imitation.Receiver("127.0.0.1", 0)
    sender = subprocess.Popen([CLI, "mxtp", "send", path, "--to", f"127.0.0.1:{receiver.port}",
                               "--rate", "240"], cwd=SOURCE,
                              stdout=subprocess.DEVNULL, stderr=subprocess.PIPE)
    try:
        # the sender parses the whole recording first: seconds on a loaded machine
        run = mobimo.imitation.Pipeline(NAO).imitate_live(receiver, frames=100, timeout=60.0)
    finally:
        sender.wait(timeout=60)
    assert run.summary["frames"] == 100 and run.summary["packets"] > 0
    assert run.summary["unstable_frames"] == 0
    assert run.q.shape[0] >= 100 and np.all(np.isfinite(run.q))
