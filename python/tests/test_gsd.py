"""frames.gsd read back: by ``read_run(...).gsd_frames()`` (cheerios's own reader) and by the
format's own package (``gsd.hoomd``), which must agree with each other and with frames.xyz."""

from __future__ import annotations

import subprocess

import numpy as np
import pytest

import cheerios

SETS = [
    "run.duration=6",
    "output.frames=true",
    "output.frame_interval=2",
    "output.gsd=true",
    "output.gsd_interval=2",
]


@pytest.fixture(scope="module")
def folder(tmp_path_factory, cli, scenarios):
    out = tmp_path_factory.mktemp("gsd") / "run"
    args = [str(cli), "run", str(scenarios / "pair.toml"), "--out", str(out), "-q"]
    for s in SETS:
        args += ["--set", s]
    subprocess.run(args, check=True)
    return out


def xyz_frames(path):
    """frames.xyz's positions, one (N, 2) array a frame (species, x, y, ...)."""
    lines = path.read_text().splitlines()
    frames, i = [], 0
    while i < len(lines):
        n = int(lines[i])
        rows = [line.split() for line in lines[i + 2 : i + 2 + n]]
        frames.append(np.array([[float(r[1]), float(r[2])] for r in rows]))
        i += n + 2
    return frames


def test_read_run_gives_the_frames_of_frames_xyz(folder):
    f = cheerios.read_run(folder).gsd_frames()
    xyz = xyz_frames(folder / "frames.xyz")
    assert len(f) == len(xyz) == 4  # t = 0, 2, 4, 6
    assert f.types == ["bead", "cylinder"]
    assert list(f.time) == [0.0, 2.0, 4.0, 6.0]
    assert f.positions.shape == (4, xyz[0].shape[0], 2)
    assert (f.typeid[-2:] == 1).all() and (f.typeid[:-2] == 0).all()
    # float32 in the file: within 1e-5 of the doubles for coordinates below 100.
    for g, x in zip(f.positions, xyz):
        np.testing.assert_allclose(g, x, rtol=0, atol=1e-5)
    # The cylinders sank, the reader does not return one frame four times.
    assert f.positions[-1, -1, 1] < f.positions[0, -1, 1]


def test_the_gsd_package_reads_the_same_positions(folder):
    hoomd = pytest.importorskip("gsd.hoomd")
    ours = cheerios.read_run(folder).gsd_frames()
    with hoomd.open(str(folder / "frames.gsd"), "r") as traj:
        assert len(traj) == len(ours)
        for i, frame in enumerate(traj):
            assert frame.configuration.step == ours.step[i]
            assert frame.configuration.dimensions == 2
            assert frame.particles.types == ["bead", "cylinder"]
            np.testing.assert_array_equal(frame.particles.typeid, ours.typeid)
            np.testing.assert_allclose(frame.particles.position[:, :2] + ours.origin, ours.positions[i], atol=1e-5)
            assert frame.log["cheerios/time"][0] == ours.time[i]


def test_a_run_without_gsd_frames_says_how_to_get_them(tmp_path, cli, scenarios):
    out = tmp_path / "plain"
    subprocess.run([str(cli), "run", str(scenarios / "single.toml"), "--out", str(out), "-q", "--set", "run.duration=1"], check=True)
    with pytest.raises(FileNotFoundError, match="output.gsd=true"):
        cheerios.read_run(out).gsd_frames()
    (tmp_path / "bad.gsd").write_bytes(b"x" * 300)
    with pytest.raises(ValueError, match="not a GSD file"):
        cheerios.read_gsd(tmp_path / "bad.gsd")
