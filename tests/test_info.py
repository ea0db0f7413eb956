"""Reproducibility: the PNG carries its render parameters; shade info shows them, --from re-renders."""
import json
import shlex

import imageio.v3 as iio
import numpy as np
import pytest
from click.testing import CliRunner

import shade
from shade.framebuffer import read_metadata
from shade_cli.main import cli

ARGS = ["sphere:2", "--size", "40x30", "--mode", "gouraud", "--eye", "0.123456789,1.1,4", "--target", "0,0,0",
        "--light", "point:2,2,2:1,0.5,0.5", "--light", "headlight:0.25", "--ks", "0.3", "--ssaa", "2", "--two-sided",
        "--overlay", "edges"]


def run(*args):
    return CliRunner().invoke(cli, [str(a) for a in args])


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
    pixels = iio.imread(first) if bits == "8" else None
    if pixels is not None:
        assert np.array_equal(iio.imread(again), pixels)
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
    r = run("render", "--from", tmp_path / "x.png")
    assert r.exit_code == 2 and "Invalid value for '--from'" in r.stderr
    assert run("render").stderr.startswith("Error: Missing argument 'MESH'")
