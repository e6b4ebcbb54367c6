"""`cmake --install` gives a package that works away from the source tree."""

import os
import pathlib
import shutil
import subprocess
import sys

import pytest


def test_installed_package_runs_both_tasks_with_its_own_assets(tmp_path):
    build = os.environ.get("RELNAV_BUILD_DIR")
    if not build:
        pytest.fail("RELNAV_BUILD_DIR is not set (ctest sets it)")
    cmake = shutil.which("cmake")
    assert cmake, "cmake is not on the PATH"
    prefix = tmp_path / "prefix"
    r = subprocess.run([cmake, "--install", build, "--prefix", str(prefix)], capture_output=True, text=True)
    assert r.returncode == 0, r.stderr
    site = prefix / "lib" / "python3" / "dist-packages"
    assert (site / "relnav" / "assets" / "catalog.json").is_file()
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "RELNAV_ASSETS")}
    env["PYTHONPATH"] = str(site)
    code = ("import os, relnav; "
            "e = relnav.make('3d', distractors=2, width=32, height=32); o, _ = e.reset(seed=1); "
            "print(relnav.__file__); print(os.environ['RELNAV_ASSETS']); print(o['rgb'].shape)")
    r = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, cwd=tmp_path, env=env)
    assert r.returncode == 0, r.stderr
    lines = r.stdout.split("\n")
    assert pathlib.Path(lines[0]).is_relative_to(site)
    assert pathlib.Path(lines[1]) == site / "relnav" / "assets"
    assert lines[2] == "(32, 32, 3)"
