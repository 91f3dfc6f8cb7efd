"""``python -m solver render``: PNG of a snapshot, GIF/MP4 of a run, one-line errors (exit 2)."""

import importlib.util
import subprocess
import sys

import numpy as np
import pytest
from _runfiles import write_run
from PIL import Image

from solver.cli import main


@pytest.fixture(scope="module")
def run_file(tmp_path_factory):
    return write_run(tmp_path_factory.mktemp("render") / "run.h5", n_snapshots=3)


def test_png_of_one_snapshot_has_the_asked_size(run_file, tmp_path, capsys):
    out = tmp_path / "damage.png"
    code = main(["render", str(run_file), "--field", "damage", "--time-us", "2.2", "--view",
                 "section", "--size", "480x320", "--out", str(out)])
    assert code == 0
    assert "snapshot 2 of 3, t = 2.00 us" in capsys.readouterr().out   # nearest to 2.2 us
    image = Image.open(out)
    assert image.format == "PNG" and image.size == (480, 320)
    pixels = np.asarray(image.convert("RGB"))
    assert len(np.unique(pixels.reshape(-1, 3), axis=0)) > 50        # a drawn scene


def test_png_views_and_hidden_materials(run_file, tmp_path):
    for view in ("back", "oblique"):
        out = tmp_path / f"{view}.png"
        assert main(["render", str(run_file), "--view", view, "--hide", "projectile",
                     "--field", "von_mises", "--size", "320x240", "--out", str(out)]) == 0
        assert Image.open(out).size == (320, 240)


def test_gif_has_one_frame_per_snapshot(run_file, tmp_path):
    out = tmp_path / "damage.gif"
    assert main(["render", str(run_file), "--all", "--size", "320x240", "--out", str(out)]) == 0
    gif = Image.open(out)
    assert gif.format == "GIF" and gif.n_frames == 3 and gif.size == (320, 240)


@pytest.mark.skipif(importlib.util.find_spec("imageio_ffmpeg") is None,
                    reason="MP4 needs imageio-ffmpeg")
def test_mp4_is_written(run_file, tmp_path):
    out = tmp_path / "damage.mp4"
    assert main(["render", str(run_file), "--size", "320x240", "--out", str(out)]) == 0
    data = out.read_bytes()
    assert len(data) > 1000 and data[4:8] == b"ftyp"                  # an MP4 container

    import imageio.v2 as imageio

    with imageio.get_reader(out) as reader:
        assert reader.count_frames() == 3


@pytest.mark.parametrize("args, message", [
    (["MISSING", "--out", "x.png"], "no run file"),
    (["RUN", "--time-us", "99", "--out", "x.png"], "outside the run's snapshots (0 to 4 us)"),
    (["RUN", "--all", "--out", "x.png"], "--all draws a movie"),
    (["RUN", "--time-us", "2", "--out", "x.gif"], "leave out --time-us"),
    (["RUN", "--out", "x.jpg"], "must end in .png, .gif or .mp4"),
    (["RUN", "--hide", "armour", "--out", "x.png"], "--hide takes"),
    (["RUN", "--size", "big", "--out", "x.png"], "--size must be"),
    (["RUN", "--field", "colour", "--out", "x.png"], "invalid choice: 'colour'"),
])
def test_bad_input_is_one_line_and_exit_2(run_file, tmp_path, args, message):
    args = [str(run_file) if a == "RUN" else str(tmp_path / "missing.h5") if a == "MISSING"
            else str(tmp_path / a) if a.startswith("x.") else a for a in args]
    done = subprocess.run([sys.executable, "-m", "solver", "render", *args],
                          capture_output=True, text=True, timeout=120)
    assert done.returncode == 2
    lines = done.stderr.strip().splitlines()
    assert len(lines) == 1 and message in lines[0], done.stderr
    assert not list(tmp_path.glob("x.*"))


def test_a_field_missing_from_the_file_is_refused(tmp_path, capsys):
    from solver.io import RunWriter

    w = RunWriter(tmp_path / "bare.h5", overwrite=True)
    w.write_metadata({}, {})
    w.write_snapshot(0.0, 0, {"x": np.zeros((4, 3)), "mat": np.zeros(4, np.int32)})
    w.finish({})
    assert main(["render", str(tmp_path / "bare.h5"), "--field", "damage",
                 "--out", str(tmp_path / "x.png")]) == 2
    assert "has no damage field" in capsys.readouterr().err


def test_the_solver_command_line_does_not_load_the_renderer():
    code = ("import sys; from solver.cli import build_parser; build_parser(); "
            "import solver.cli.render; "
            "print(sorted(m for m in sys.modules if m.split('.')[0] in "
            "('pyvista', 'panel', 'vtk', 'vtkmodules', 'explorer')))")
    done = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True,
                          timeout=120)
    assert done.returncode == 0, done.stderr
    assert done.stdout.strip() == "[]"
