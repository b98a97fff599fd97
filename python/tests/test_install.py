"""`cmake --install` puts the package under the prefix's site-packages: importable from there
alone (no build tree on the path), with its stubs."""
import os
import pathlib
import subprocess
import sys

import pytest

BUILD = os.environ.get("MOBIMO_BUILD_DIR")


def test_installed_package_imports_and_computes(tmp_path):
    if not BUILD:
        pytest.skip("MOBIMO_BUILD_DIR not set (run through CTest)")
    subprocess.run(["cmake", "--install", BUILD, "--component", "python", "--prefix", str(tmp_path)],
                   check=True, capture_output=True)
    (init,) = list(tmp_path.rglob("mobimo/__init__.py"))
    site = init.parent.parent
    assert site.name in ("site-packages", "dist-packages")
    assert {p.name for p in init.parent.glob("*.pyi")} == {
        f"{n}.pyi" for n in ("core", "collision", "scene", "world", "plan", "imitation", "motor", "reach", "assist",
                         "control", "nav", "manip", "bci")}
    # the BCI extension (it links libtorch) beside the main one, imported by mobimo/bci.py
    assert (init.parent / "bci.py").is_file() and list(init.parent.glob("_mobimo_bci*.so"))
    env = {k: v for k, v in os.environ.items() if k != "PYTHONPATH"}
    env["PYTHONPATH"] = str(site)
    models = pathlib.Path(os.environ["MOBIMO_SOURCE_DIR"]) / "models" / "omnirob.urdf"
    code = ("import mobimo, numpy; m = mobimo.core.Model(%r); "
            "print(mobimo.__file__); print(m.nq, m.frame_pose(m.neutral(), 'tcp').shape)" % str(models))
    done = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True,
                          cwd=tmp_path, check=True)
    where, shape = done.stdout.splitlines()
    assert where.startswith(str(tmp_path))
    assert shape == "10 (4, 4)"
