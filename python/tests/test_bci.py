"""mobimo.bci against independent truths: an EDF+ file written by the binding decoded here by a
NumPy reader of the EDF+ layout (header fields, int16 records, digital-to-physical scaling, the
annotation TALs); Ledoit-Wolf against scikit-learn's formula written in NumPy; CSP filters
satisfying their generalised eigenproblem; and `bci info --json` / `bci train --net fbcsp
--json` of the CLI equal to the binding's on the same file (timings aside)."""
import numpy as np
import pytest

import mobimo
from mobimo import bci
from conftest import cli_json


def read_edf(path):
    """EDF+ decoded from the bytes: {labels, rates, data (physical, per signal), annotations}."""
    raw = open(path, "rb").read()
    field = lambda a, b: raw[a:b].decode("ascii").strip()
    records, duration, ns = int(field(236, 244)), float(field(244, 252)), int(field(252, 256))
    pos = 256

    def column(width):
        nonlocal pos
        values = [raw[pos + i * width:pos + (i + 1) * width].decode("ascii").strip() for i in range(ns)]
        pos += ns * width
        return values
    labels = column(16)
    column(80)
    column(8)
    pmin, pmax = np.array(column(8), float), np.array(column(8), float)
    dmin, dmax = np.array(column(8), float), np.array(column(8), float)
    column(80)
    per_record = np.array(column(8), int)
    column(32)
    assert pos == int(field(184, 192))
    body = np.frombuffer(raw[pos:], dtype="<i2").reshape(records, per_record.sum())
    offsets = np.concatenate([[0], np.cumsum(per_record)])
    data, annotations = {}, []
    for s, label in enumerate(labels):
        block = body[:, offsets[s]:offsets[s + 1]]
        if label == "EDF Annotations":
            for tal in block.tobytes().split(b"\x00"):
                parts = tal.split(b"\x14")
                if len(parts) < 3 or not parts[1]:
                    continue  # padding or a record's time-keeping TAL
                onset, _, length = parts[0].partition(b"\x15")
                annotations.append((float(onset), float(length) if length else -1.0,
                                    parts[1].decode()))
            continue
        scale = (pmax[s] - pmin[s]) / (dmax[s] - dmin[s])
        data[label] = (block.ravel().astype(float) - dmin[s]) * scale + pmin[s]
    rates = {label: per_record[s] / duration for s, label in enumerate(labels)}
    steps = {label: (pmax[s] - pmin[s]) / (dmax[s] - dmin[s]) for s, label in enumerate(labels)}
    return {"labels": labels, "rates": rates, "data": data, "annotations": annotations,
            "steps": steps}


@pytest.fixture(scope="module")
def session_file(tmp_path_factory):
    recording = bci.synthesize_session(subject_seed=2, trials=30, noise_seed=1)
    path = str(tmp_path_factory.mktemp("bci") / "s2.edf")
    bci.write_edf(path, recording)
    return recording, path


def test_synthetic_session(session_file):
    recording, _ = session_file
    assert recording.channels == bci.electrode_names() and len(recording.channels) == 64
    assert recording.data.shape == (64, recording.samples) and recording.data.dtype == np.float32
    assert recording.rate_hz == 250.0
    cues = [a for a in recording.annotations if a.text in bci.task_names()]
    assert len(cues) == 30 and all(a.duration_s == 4.0 for a in cues)
    assert bci.electrode_position("Cz") == pytest.approx([0.0, 0.0], abs=1e-12)
    assert recording.channel_index("cz") == recording.channels.index("Cz")


def test_edf_written_is_the_recording(session_file):
    recording, path = session_file
    edf = read_edf(path)
    assert edf["labels"][:64] == recording.channels and edf["labels"][64] == "EDF Annotations"
    n = recording.samples
    for k, name in enumerate(recording.channels):
        assert edf["rates"][name] == 250.0
        decoded = edf["data"][name]
        assert len(decoded) >= n  # the last record is padded with zeros
        np.testing.assert_allclose(decoded[n:], 0, atol=edf["steps"][name])
        np.testing.assert_allclose(decoded[:n], recording.data[k], atol=1.5 * edf["steps"][name])  # quantisation, 8-character header ranges
    ours = [(a.onset_s, a.duration_s, a.text) for a in recording.annotations]
    assert [t for _, _, t in edf["annotations"]] == [t for _, _, t in ours]
    np.testing.assert_allclose([o for o, _, _ in edf["annotations"]], [o for o, _, _ in ours], atol=1e-3)
    np.testing.assert_allclose([d for _, d, _ in edf["annotations"]], [d for _, d, _ in ours], atol=1e-3)
    back = bci.read(path)
    assert back.channels == recording.channels and back.samples >= n
    for k, name in enumerate(recording.channels):
        np.testing.assert_allclose(back.data[k, :n], edf["data"][name][:n], atol=1e-3 + 1e-6 * np.abs(edf["data"][name][:n]).max())


def test_info_equals_the_cli_json(session_file):
    _, path = session_file
    info = bci.read_info(path)
    assert info.format == "EDF+" and len(info.channels) == 64
    assert bci.info_json(path) == cli_json("bci", "info", path)


def sklearn_ledoit_wolf(x):
    n, p = x.shape
    emp = x.T @ x / n
    x2 = x ** 2
    trace = x2.sum(axis=0) / n
    mu = trace.sum() / p
    beta_ = (x2.T @ x2).sum()
    delta_ = ((x.T @ x) ** 2).sum() / n ** 2
    beta = (beta_ / n - delta_) / (p * n)
    delta = (delta_ - 2 * mu * trace.sum() + p * mu ** 2) / p
    shrinkage = 0.0 if beta == 0 else min(beta, delta) / delta
    return (1 - shrinkage) * emp + shrinkage * mu * np.eye(p), shrinkage


def test_ledoit_wolf_is_scikit_learns():
    rng = np.random.default_rng(4)
    for n, p in ((30, 10), (200, 5), (8, 12)):
        x = rng.normal(size=(n, p)) @ rng.normal(size=(p, p))
        x -= x.mean(axis=0)
        cov, s = bci.ledoit_wolf(x)
        truth, s_truth = sklearn_ledoit_wolf(x)
        assert s == pytest.approx(s_truth, rel=1e-9, abs=1e-12)
        np.testing.assert_allclose(cov, truth, rtol=1e-9, atol=1e-12)


def test_csp_filters_solve_the_generalised_eigenproblem():
    rng = np.random.default_rng(5)
    a, b = rng.normal(size=(6, 40)), rng.normal(size=(6, 40)) * np.arange(1, 7)[:, None]
    ck, cr = a @ a.T / 40, b @ b.T / 40
    w = bci.csp_filters(ck, cr, 2)
    assert w.shape == (6, 4)
    # all generalised eigenvalues, by whitening with the Cholesky factor of ck + cr
    l = np.linalg.cholesky(ck + cr)
    li = np.linalg.inv(l)
    eigenvalues = np.sort(np.linalg.eigvalsh(li @ ck @ li.T))
    lambdas = []
    for col in w.T:
        lam = col @ ck @ col / (col @ (ck + cr) @ col)
        np.testing.assert_allclose(ck @ col, lam * (ck + cr) @ col, atol=1e-9 * np.abs(ck @ col).max())
        lambdas.append(lam)
    np.testing.assert_allclose(sorted(lambdas[:2]), eigenvalues[-2:], rtol=1e-9)
    np.testing.assert_allclose(sorted(lambdas[2:]), eigenvalues[:2], rtol=1e-9)


def test_fbcsp_training_equals_the_cli_json(session_file, tmp_path):
    _, path = session_file
    result = bci.train([path], net="fbcsp", out=str(tmp_path / "ours.json"))
    ours = result.to_json()
    cli = cli_json("bci", "train", path, "--net", "fbcsp", "--out", str(tmp_path / "cli.json"))
    assert set(ours) == set(cli)
    for key in set(cli) - {"train_s", "fbcsp_train_s", "model"}:
        assert ours[key] == cli[key], key
    assert result.trials_test == sum(map(sum, result.confusion))
    assert result.accuracy == pytest.approx(np.trace(result.confusion) / result.trials_test)


def test_bad_input(tmp_path):
    with pytest.raises(mobimo.SignalError, match="missing.edf"):
        bci.read(str(tmp_path / "missing.edf"))
    with pytest.raises(ValueError, match="rows"):
        bci.Recording(["C3", "C4"], 250.0, np.zeros((3, 10), np.float32))
    with pytest.raises(ValueError, match="flavor"):
        bci.write_edf(str(tmp_path / "x.edf"), bci.Recording(["C3"], 250.0, np.zeros((1, 250), np.float32)), "gdf")
