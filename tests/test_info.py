"""Reproducibility: the PNG carries its render parameters; shade info shows them, --from re-renders."""
import json
import shlex

import imageio.v3 as iio
import numpy as np
import pytest

import shade
from shade.metadata import read as read_metadata

from conftest import run

ARGS = ["sphere:2", "--size", "40x30", "--mode", "gouraud", "--eye", "0.123456789,1.1,4", "--target", "0,0,0",
        "--light", "point:2,2,2:1,0.5,0.5", "--light", "headlight:0.25", "--ks", "0.3", "--ssaa", "2", "--two-sided",
        "--overlay", "edges", "--ns", "0", "--crease", "0", "--elevation", "0"]  # zeros must survive too


@pytest.mark.parametrize("bits", ["8", "16"])
def test_the_png_carries_the_parameters_and_from_renders_it_again(tmp_path, bits):
    first, again = tmp_path / "a.png", tmp_path / "b.png"
    assert run("render", *ARGS, "--bit-depth", bits, "-o", first).exit_code == 0
    meta = read_metadata(first)
    assert meta["command"] == "render" and meta["mesh"] == "sphere:2" and meta["shade"] == shade.__version__
    o = meta["options"]
    assert (o["mode"], o["size"], o["eye"], o["ks"], o["ssaa"], o["two_sided"], o["bit_depth"]) == (
        "gouraud", [40, 30], [0.123456789, 1.1, 4.0], [0.3, 0.3, 0.3], 2, True, bits)
    assert o["lights"] == [["point", [2.0, 2.0, 2.0], [1.0, 0.5, 0.5]], ["headlight", None, [0.25, 0.25, 0.25]]]
    assert "output" not in o and "verbose" not in o
    r = run("render", "--from", first, "-o", again)
    assert r.exit_code == 0, r.output
    assert first.read_bytes() == again.read_bytes()  # the same pixels and the same parameters, 8 or 16 bits
    assert read_metadata(again) == meta
    r = run("render", "--from", first, "--mode", "phong", "-o", tmp_path / "c.png")  # options given here win
    assert r.exit_code == 0 and read_metadata(tmp_path / "c.png")["options"]["mode"] == "phong"
    assert read_metadata(tmp_path / "c.png")["options"]["eye"] == [0.123456789, 1.1, 4.0]


def test_info_prints_the_options_and_a_command_that_makes_the_same_image(tmp_path):
    first = tmp_path / "a.png"
    assert run("render", *ARGS, "-o", first).exit_code == 0
    r = run("info", first)
    assert r.exit_code == 0
    lines = r.stdout.splitlines()
    assert lines[0] == f"{first}: shade {shade.__version__} render of sphere:2"
    assert "    --eye 0.123456789,1.1,4" in lines and "    --two-sided on" in lines
    assert "    --ns 0" in lines and "    --crease 0" in lines  # a value of 0 is not a default
    assert "    --light point:2,2,2:1,0.5,0.5  headlight:0.25,0.25,0.25" in lines
    assert not any("--fov" in line for line in lines)  # options at their defaults are not listed
    command = next(line for line in lines if line.startswith("to render it again: ")).split(": ", 1)[1]
    words = shlex.split(command)
    assert words[:3] == ["shade", "render", "sphere:2"]
    assert run(*words[1:], "-o", tmp_path / "b.png").exit_code == 0
    assert np.array_equal(iio.imread(tmp_path / "b.png"), iio.imread(first))
    assert json.loads(run("info", first, "--json").stdout) == read_metadata(first)


def test_a_png_without_parameters(tmp_path):
    iio.imwrite(tmp_path / "x.png", np.zeros((4, 4, 3), np.uint8))
    r = run("info", tmp_path / "x.png")
    assert r.exit_code == 1
    assert r.stderr == f"Error: {tmp_path / 'x.png'} carries no shade render parameters (was it written by shade " \
                       "render?)\n"
    r = run("render", "--from", tmp_path / "x.png")  # a bad PNG is bad input (exit 1), as for info
    assert r.exit_code == 1
    assert r.stderr == f"Error: --from {tmp_path / 'x.png'} carries no shade render parameters (was it written by " \
                       "shade render?)\n"
    assert run("render").stderr.startswith("Error: Missing argument 'MESH'")


def test_from_never_overwrites_its_source_and_typed_options_win(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run("render", "sphere:1", "--size", "16x12", "--fit", "0.1", "--ortho").exit_code == 0
    src = tmp_path / "sphere-1_phong.png"
    before = src.read_bytes()
    r = run("render", "--from", src)  # the default name is the source itself
    assert r.exit_code == 1 and r.stderr == "Error: output sphere-1_phong.png is the --from image; choose another -o\n"
    assert src.read_bytes() == before
    r = run("render", "--from", src, "--eye", "0,0,4", "--no-ortho", "-o", "b.png")  # a typed eye drops the fit
    assert r.exit_code == 0, r.output
    o = read_metadata(tmp_path / "b.png")["options"]
    assert o["ortho"] is False and o["eye"] == [0.0, 0.0, 4.0]
    r = run("render", "--from", src, "cube", "-o", "c.png")  # a typed MESH replaces the stored one
    assert r.exit_code == 0 and read_metadata(tmp_path / "c.png")["mesh"] == "cube"


def test_outputs_that_would_overwrite_each_other_are_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    r = run("render", "sphere:1", "--size", "8x6", "-o", "a.png", "--depth", "a.png")
    assert r.exit_code == 2 and "--depth a.png would overwrite another output" in r.stderr
    r = run("render", "sphere:1", "--size", "8x6", "-o", "a.png", "--depth", "a_normals.png", "--aux", "normals")
    assert r.exit_code == 2 and list(tmp_path.iterdir()) == []
