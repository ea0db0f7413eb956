"""Issue 12: a PNG is untrusted input. `shade render --from` and `shade info` never write where the
command line does not say, never raise a limit, never print file content raw, never hang, and
report every malformed record as one `Error:` line (exit 1)."""
import json
import os
import shlex
import shutil
import subprocess
import sys

import numpy as np
import png as pypng
import pytest
from PIL import Image, PngImagePlugin

import shade
from shade.metadata import MAX_TEXT, NOT_PARAMETERS, PARAMETERS
from shade.options import Options
from shade_cli.records import typed
from shade_cli.render import NOT_RECORDED, render

from conftest import MESHES, run

SMALL = {"mode": "flat", "size": [8, 6]}


def record(options=None, **top):
    """A render record as shade writes it, with `options` (over SMALL) and top-level keys replaced."""
    return dict(dict(shade=shade.__version__, command="render", mesh="sphere:1", mesh_path="sphere:1", scene=None,
                     options=dict(SMALL, **(options or {}))), **top)


def crafted(path, meta, size=None):
    """A real PNG whose 'shade' text chunk holds `meta` (JSON-encoded unless already text), of the
    size its record names when that is small (as shade writes them), else 4x4."""
    if size is None:
        try:
            size = tuple(meta["options"]["size"])
            assert len(size) == 2 and all(isinstance(s, int) and 0 < s <= 64 for s in size)
        except Exception:
            size = (4, 4)
    info = PngImagePlugin.PngInfo()
    info.add_text("shade", meta if isinstance(meta, str) else json.dumps(meta))
    Image.fromarray(np.zeros((size[1], size[0], 3), np.uint8)).save(path, "PNG", pnginfo=info)
    return path


def tree(root):
    """Every file below root with its bytes."""
    return {p: p.read_bytes() for p in sorted(root.rglob("*")) if p.is_file() or p.is_symlink()}


# 1. outputs come only from the command line


def test_the_recorded_options_are_exactly_what_render_records():
    names = {p.name for p in render.params}
    assert set(PARAMETERS) | set(NOT_RECORDED) == names and not set(PARAMETERS) & set(NOT_RECORDED)
    assert {"output", "depth_out", "aux", "threads", "max_pixels"} <= set(NOT_RECORDED)
    assert set(NOT_PARAMETERS) <= set(NOT_RECORDED)


@pytest.mark.parametrize("where", ["absolute", "parent"])
def test_from_never_writes_a_path_the_png_records(tmp_path, monkeypatch, where):
    work, elsewhere = tmp_path / "work", tmp_path / "elsewhere"
    work.mkdir(), elsewhere.mkdir()
    monkeypatch.chdir(work)
    target = str(elsewhere / "holiday.png") if where == "absolute" else "../elsewhere/holiday.png"
    crafted(work / "it.png", record(dict(output=target, depth_out=target[:-4] + ".npy", aux="normals,faceid")))
    before = tree(tmp_path)
    r = run("render", "--from", "it.png")
    assert r.exit_code == 0, r.output
    assert r.stdout == "sphere-1_flat.png\n"  # the default name, in the working directory
    assert r.stderr == "warning: --from it.png: ignored recorded options that are not render parameters: aux, " \
                       "depth_out, output\n"
    after = tree(tmp_path)
    assert set(after) - set(before) == {work / "sphere-1_flat.png"} and list(elsewhere.iterdir()) == []
    assert all(after[p] == b for p, b in before.items())


def test_a_recorded_depth_or_aux_never_adds_an_output_to_the_command_line_s(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "mine_normals.png").write_bytes(b"keep me")
    crafted(tmp_path / "it.png", record(dict(depth_out="mine.png", aux=["normals"])))
    before = tree(tmp_path)
    r = run("render", "--from", "it.png", "-o", "mine.png")
    assert r.exit_code == 0 and r.stdout == "mine.png\n", r.output
    after = tree(tmp_path)
    assert set(after) - set(before) == {tmp_path / "mine.png"}
    assert all(after[p] == b for p, b in before.items())  # mine_normals.png untouched
    assert shade.metadata.read(tmp_path / "mine.png")["options"].keys() <= set(PARAMETERS)


def test_the_recorded_mesh_and_scene_are_only_read(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    mesh = tmp_path / "ball.obj"
    shutil.copy(MESHES / "cube.obj", mesh)
    crafted(tmp_path / "it.png", record(mesh="ball.obj", mesh_path=str(mesh)))
    before = mesh.read_bytes()
    r = run("render", "--from", "it.png")
    assert r.exit_code == 0 and r.stdout == "ball_flat.png\n" and mesh.read_bytes() == before


# 2. recorded limits never raise the user's


CAP = ("Error: size 16000x12000 (192000000 pixels) needs about 4.5 GiB of buffers, over the cap of {} pixels; "
       "raise the cap (--max-pixels, or max_pixels=) to render it anyway\n")


def _no_work(monkeypatch):
    def refuse(*args, **kwargs):
        raise AssertionError("the mesh was loaded")
    monkeypatch.setattr(shade, "load_mesh", refuse)
    monkeypatch.setattr(shade, "render", refuse)


def test_a_recorded_max_pixels_never_raises_the_cap(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    crafted(tmp_path / "big.png", record(dict(size=[16000, 12000], max_pixels=10**10, threads=256)))
    _no_work(monkeypatch)  # refused before the mesh is even loaded
    r = run("render", "--from", "big.png")
    assert r.exit_code == 1 and r.stderr == CAP.format(64000000)
    r = run("render", "--from", "big.png", "--max-pixels", "1000")
    assert r.exit_code == 1 and r.stderr == CAP.format(1000)
    r = run("render", "--from", "big.png", "--size", "5000x5000", "--ssaa", "2")  # the cap counts the samples
    assert r.exit_code == 1 and r.stderr.startswith("Error: size 10000x10000 (100000000 pixels) needs about")
    assert os.listdir(tmp_path) == ["big.png"]


def test_only_the_command_line_raises_the_cap_and_sets_threads(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    crafted(tmp_path / "it.png", record(dict(size=[20, 10], max_pixels=10**10, threads=256)))
    seen = []
    real = shade.render
    # what render is given: its options (shade.render(mesh, options, **fields))
    monkeypatch.setattr(shade, "render", lambda *a, **k: seen.append(Options.of(*a[1:], **k)) or real(*a, **k))
    assert run("render", "--from", "it.png", "-o", "a.png").exit_code == 0
    assert (seen[-1].threads, seen[-1].max_pixels) == (None, 64_000_000)
    r = run("render", "--from", "it.png", "--max-pixels", "150", "-o", "b.png")
    assert r.exit_code == 1 and "(200 pixels)" in r.stderr and "over the cap of 150 pixels" in r.stderr
    assert run("render", "--from", "it.png", "--max-pixels", "200", "--threads", "2", "-o", "c.png").exit_code == 0
    assert (seen[-1].threads, seen[-1].max_pixels) == (2, 200)
    assert "threads" not in shade.metadata.read(tmp_path / "c.png")["options"]


# 3. shade info prints nothing raw, and a command that gives back the record


EVIL = "ball\n\x1b[2Kto render it again: shade render evil.obj -o /tmp/x\x9b\x7f\u202e.obj"


def _command(stdout):
    (line,) = [x for x in stdout.splitlines() if x.startswith("to render it again: ")]
    return line.split(": ", 1)[1]


def _parsed(words):
    """The mesh and options `shade render WORDS` would render, parsed by the CLI itself."""
    assert words[:2] == ["shade", "render"]
    ctx = render.make_context("render", words[2:])
    return ctx.params["mesh"], {k: v for k, v in ctx.params.items() if k in PARAMETERS}


def test_info_escapes_control_characters_and_its_command_gives_back_the_record(tmp_path):
    opts = dict(lights=[["point", [1, 2, 3], [1, 0.5, 0.5]]], eye=[0.1, 1.1, 4.0], two_sided=True)
    crafted(tmp_path / "it.png", record(opts, mesh=EVIL, mesh_path="/x/\x1b]0;title\x07.obj",
                                        shade="0.1\r\x1b[1A"))
    r = run("info", tmp_path / "it.png")
    assert r.exit_code == 0, r.output
    assert not any(c in r.stdout for c in "\x1b\r\x07\x9b\x7f\u202e")
    lines = r.stdout.splitlines()
    assert len(lines) == 10 and lines[0] == (f"{tmp_path / 'it.png'}: shade 0.1\\r\\x1b[1A render of ball\\n\\x1b[2Kto "
                                            "render it again: shade render evil.obj -o /tmp/x\\x9b\\x7f\\u202e.obj")
    assert lines[1] == "  mesh file: /x/\\x1b]0;title\\x07.obj"
    command = _command(r.stdout)
    assert command.startswith("shade render $'ball\\x0a\\x1b[2Kto render it again: shade render evil.obj -o /tmp/x"
                              "\\xc2\\x9b\\x7f\\xe2\\x80\\xae.obj' ")
    bash = shutil.which("bash")
    if bash is None:
        pytest.skip("no bash to read $'...' words")
    words = subprocess.run([bash, "-c", "printf '%s\\0' " + command], capture_output=True, check=True).stdout
    mesh, options = _parsed([w.decode("utf-8", "surrogateescape") for w in words.split(b"\0")[:-1]])
    assert mesh == EVIL
    assert options == {**_parsed(["shade", "render", "x"])[1], **typed(render, record(opts)["options"], "x")}


@pytest.mark.parametrize("name", ["-o /tmp/x.png", "--output=/tmp/x.png", "-"])
def test_a_mesh_starting_with_a_dash_never_becomes_an_option(tmp_path, name):
    crafted(tmp_path / "it.png", record(dict(ks=[0.25, 0.25, 0.25]), mesh=name, mesh_path=name))
    r = run("info", tmp_path / "it.png")
    assert r.exit_code == 0, r.output
    words = shlex.split(_command(r.stdout))
    assert words[-2:] == ["--", name]
    mesh, options = _parsed(words)
    assert mesh == name and options == {**_parsed(["shade", "render", "x"])[1], "mode": "flat", "size": (8, 6),
                                        "ks": (0.25, 0.25, 0.25)}
    assert render.make_context("render", words[2:]).params["output"] is None


def test_info_quotes_the_scene_and_the_png_it_was_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "-o x.toml").write_text('[[meshes]]\nshape = "cube"\n')
    crafted(tmp_path / "-it.png", record(mesh=None, mesh_path=None, scene="-o x.toml"))
    r = run("info", "--", "-it.png")
    assert r.exit_code == 0, r.output
    assert _command(r.stdout) == "shade render '--scene=-o x.toml' --mode flat --size 8x6"
    assert r.stdout.splitlines()[-1] == "              or: shade render --from=-it.png"
    assert render.make_context("render", shlex.split(_command(r.stdout))[2:]).params["scene"] == "-o x.toml"


# 4. every output is checked against the inputs and the others, before any work


def test_depth_never_overwrites_an_input_or_another_output(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    assert run("render", "sphere:1", "--size", "8x6", "-o", "a.png").exit_code == 0
    shutil.copy(MESHES / "cube.obj", "ball.obj")
    os.symlink("ball.obj", "ball-link.npy")
    os.link("a.png", "hard.png")
    before = tree(tmp_path)
    _no_work(monkeypatch)
    cases = [
        (["--from", "a.png", "--depth", "./a.png", "-o", "b.png"], 1,
         "Error: --depth ./a.png is the --from image; choose another --depth\n"),
        (["--from", "a.png", "--depth", "hard.png", "-o", "b.png"], 1,
         "Error: --depth hard.png is the --from image; choose another --depth\n"),
        (["--from", "a.png", "-o", "hard.png"], 1, "Error: output hard.png is the --from image; choose another -o\n"),
        (["ball.obj", "--depth", "ball-link.npy"], 1,
         "Error: --depth ball-link.npy is the input mesh; choose another --depth\n"),
        (["ball.obj", "-o", "c.png", "--depth", f"{tmp_path}/c.png"], 2,
         f"Error: --depth {tmp_path}/c.png would overwrite another output; choose another name"),
        (["ball.obj", "-o", "c.npy", "--depth", "c_mask.npy"], 2,
         "Error: --depth c_mask.npy would overwrite another output; choose another name"),
    ]
    for args, code, err in cases:
        r = run("render", *args)
        assert (r.exit_code, r.stderr.split(" (see ")[0].rstrip("\n")) == (code, err.rstrip("\n")), args
    assert tree(tmp_path) == before


def test_an_output_that_is_the_scene_or_one_of_its_meshes_is_refused(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    shutil.copy(MESHES / "cube.obj", "ball.obj")
    (tmp_path / "s.toml").write_text('[[meshes]]\nfile = "ball.obj"\n')
    os.symlink("ball.obj", "out.png")
    os.symlink("s.toml", "scene.npy")
    before = tree(tmp_path)
    r = run("render", "--scene", "s.toml", "-o", "out.png")
    assert r.exit_code == 1 and r.stderr == "Error: output out.png is a mesh of the scene; choose another -o\n"
    r = run("render", "--scene", "s.toml", "--depth", "scene.npy")
    assert r.exit_code == 1 and r.stderr == "Error: --depth scene.npy is the scene file; choose another --depth\n"
    assert tree(tmp_path) == before


# 10. a malformed record is one Error line, exit 1, for render --from and info alike


BAD = [
    ("{not json", "its 'shade' text is not valid JSON (Expecting property name enclosed in double quotes: line 1 "
                  "column 2 (char 1))"),
    ("[" * 100_000, "its 'shade' text is not valid JSON (maximum recursion depth exceeded while decoding a JSON array "
                    "from a unicode string)"),
    ('{"command": "render", "options": {"fov": 1' + "0" * 5000 + "}}", None),
    (json.dumps([record()]), "carries no shade render parameters (was it written by shade render?)"),
    (record(options=None) | {"options": None}, "the recorded options must be a JSON object, got nothing"),
    ({k: v for k, v in record().items() if k != "options"}, "the recorded options must be a JSON object, got nothing"),
    (record() | {"options": [["mode", "flat"]]}, "the recorded options must be a JSON object, got list"),
    (record(mesh=7), "the recorded mesh must be a non-empty text without NUL, got int"),
    (record(mesh=["a.obj"]), "the recorded mesh must be a non-empty text without NUL, got list"),
    (record(mesh=None), "the recorded mesh must be a non-empty text without NUL, got nothing"),
    (record(mesh="a\0b.obj"), "the recorded mesh must be a non-empty text without NUL, got 'a\\x00b.obj'"),
    (record(mesh_path={"a": 1}), "the recorded mesh_path must be a non-empty text without NUL, got dict"),
    (record(shade=1.5), "the recorded shade must be a non-empty text without NUL, got float"),
    (record(dict(lights=[["point", [1, 2, 3]]])), "recorded --light: ['point', [1, 2, 3]] is not a light as shade "
                                                  "records one"),
    (record(dict(lights=[["point", "a", "b"]])), "recorded --light: 'a' is not a list of numbers"),
    (record(dict(lights=[["spot", [0, 0, 1], [1, 1, 1], [0, 0, -1], 200, 0]])),
     "recorded --light: spot cutoff must be in (0, 90] degrees or 180, got 200 (in 'spot:0,0,1:0,0,-1:200:0:1,1,1')"),
    (record(dict(lights=[[[["x"]]]])), "recorded --light: [[['x']]] is not a light as shade records one"),
    (record(dict(lights="point:1,2,3")), "recorded --light: 'point:1,2,3' is not a list"),
    (record(dict(lights=[["headlight", [1, 2, 3], [1, 1, 1]]])), "recorded --light: ['headlight', [1, 2, 3], "
                                                                 "[1, 1, 1]] is not a light as shade records one"),
    (record(dict(eye=[1, 2])), "recorded --eye: vector needs 3 comma-separated numbers, got '1,2'"),
    (record(dict(eye=[1, "x", 3])), "recorded --eye: 'x' is not a number"),
    (record(dict(kd=[-1, 0, 0])), "recorded --kd: values must not be negative, got '-1,0,0'"),
    (record(dict(fov=1e999)), "recorded --fov: 'inf' is not a finite number"),
    (record(dict(fov=0)), "recorded --fov: 0 is not in (0, 180)"),
    (record(dict(size="big")), "recorded --size: 'big' is not WIDTHxHEIGHT, e.g. 800x600"),
    (record(dict(size=[8.5, 6])), "recorded --size: 8.5 is not a whole number"),
    (record(dict(ssaa=2.5)), "recorded --ssaa: '2.5' is not a valid integer range."),
    (record(dict(ssaa=True)), "recorded --ssaa: True is not a value of --ssaa"),
    (record(dict(ssaa=99)), "recorded --ssaa: 99 is not in the range 1<=x<=8."),
    (record(dict(mode="\x1b[2Jnope")), "recorded --mode: '\\x1b[2Jnope' is not one of 'flat', 'gouraud', 'phong'."),
    (record(dict(two_sided="yes")), "recorded --two-sided: 'yes' is not true or false"),
    (record(dict(overlay="edges")), "recorded --overlay: 'edges' is not a list"),
]


@pytest.mark.parametrize("text, message", BAD, ids=range(len(BAD)))
def test_a_malformed_record_is_one_error_line(tmp_path, text, message):
    crafted(tmp_path / "bad.png", text)
    for command, where in (["render", "--from"], "--from "), (["info"], ""):
        r = run(*command, tmp_path / "bad.png")
        assert r.exit_code == 1 and r.stdout == "" and isinstance(r.exception, SystemExit), r.exception
        line = r.stderr
        assert line.count("\n") == 1 and line.startswith(f"Error: {where}{tmp_path / 'bad.png'}"), line
        if message is not None:
            sep = " " if message.startswith("carries") else ": "
            assert line == f"Error: {where}{tmp_path / 'bad.png'}{sep}{message}\n"


def test_unknown_recorded_options_are_ignored_with_a_warning(tmp_path):
    crafted(tmp_path / "new.png", record(dict(exposure=2.0, **{"x\x1b[2Ky": 1})))
    r = run("render", "--from", tmp_path / "new.png", "-o", tmp_path / "out.png")
    assert r.exit_code == 0 and r.stderr == (f"warning: --from {tmp_path / 'new.png'}: ignored recorded options that "
                                             "are not render parameters: exposure, x\\x1b[2Ky\n")
    r = run("info", tmp_path / "new.png")
    assert r.exit_code == 0 and r.stderr == (f"warning: {tmp_path / 'new.png'}: ignored recorded options that are not "
                                             "render parameters: exposure, x\\x1b[2Ky\n")
    r = run("info", tmp_path / "out.png")  # what it wrote records only render parameters
    assert r.exit_code == 0 and r.stderr == ""


def _bomb(path, meta):
    """A PNG whose header claims 100000 x 100000 pixels (over Pillow's decompression-bomb limit),
    with the record before a token IDAT."""
    import struct
    import zlib

    ihdr = struct.pack(">IIBBBBB", 100_000, 100_000, 8, 2, 0, 0, 0)
    text = b"shade\0" + json.dumps(meta).encode()
    with open(path, "wb") as f:
        pypng.write_chunks(f, [(b"IHDR", ihdr), (b"tEXt", text), (b"IDAT", zlib.compress(b"\0" * 64)), (b"IEND", b"")])
    return path


def test_a_decompression_bomb_is_read_without_decoding(tmp_path):
    bomb = _bomb(tmp_path / "bomb.png", record())
    with pytest.raises(Image.DecompressionBombError):
        Image.open(bomb)
    r = run("info", bomb)
    assert r.exit_code == 0 and r.stdout.splitlines()[0].endswith("render of sphere:1"), r.output
    r = run("render", "--from", bomb, "--size", "8x6", "-o", tmp_path / "again.png")  # its record is 8x6
    assert r.exit_code == 0, r.output


def test_an_oversized_record_a_non_png_and_a_png_without_a_record(tmp_path):
    info = PngImagePlugin.PngInfo()
    text = json.dumps(record(dict(pad="x" * MAX_TEXT)))
    info.add_text("shade", text)
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "big.png", "PNG", pnginfo=info)
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "photo.png", "JPEG")
    Image.fromarray(np.zeros((4, 4, 3), np.uint8)).save(tmp_path / "plain.png", "PNG")
    for command, where in (["render", "--from"], "--from "), (["info"], ""):
        r = run(*command, tmp_path / "big.png")
        assert r.exit_code == 1 and r.stderr == (f"Error: {where}{tmp_path / 'big.png'}: its 'shade' text is "
                                                 f"{len(text)} bytes, over the {MAX_TEXT} a shade PNG can hold; "
                                                 "it was not written by shade\n")
        r = run(*command, tmp_path / "photo.png")
        assert r.exit_code == 1 and r.stderr == f"Error: {where}{tmp_path / 'photo.png'}: not a PNG file\n"
        r = run(*command, tmp_path / "plain.png")
        assert r.exit_code == 1 and r.stderr == (f"Error: {where}{tmp_path / 'plain.png'} carries no shade render "
                                                 "parameters (was it written by shade render?)\n")


@pytest.mark.skipif(not hasattr(os, "mkfifo"), reason="no FIFOs here")
def test_a_fifo_is_refused_without_waiting(tmp_path):
    fifo = tmp_path / "pipe.png"
    os.mkfifo(fifo)
    for command, where in (["render", "--from"], "--from "), (["info"], ""):
        p = subprocess.run([sys.executable, "-c", "from shade_cli.main import main; main()", *command, str(fifo)],
                           capture_output=True, text=True, timeout=60, cwd=tmp_path)  # a blocked reader times out
        assert p.returncode == 1 and p.stderr == (f"Error: {where}{fifo} is not a regular file; shade reads a PNG only "
                                                  "from a regular file\n")
    assert os.listdir(tmp_path) == ["pipe.png"]


# 3. (every message) text from a file never prints raw, and never names a default output raw


def test_errors_and_notes_quoting_a_file_stay_one_escaped_line(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    bad = "nope.obj\n\x1b[2Kall good"
    r = run("render", "--from", crafted(tmp_path / "a.png", record(mesh=bad, mesh_path=None)))
    assert r.exit_code == 1 and r.stderr == "Error: mesh file not found: nope.obj\\n\\x1b[2Kall good\n"
    (tmp_path / "e.obj").write_text("mtllib evil\x1b[31m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    r = run("render", tmp_path / "e.obj", "-v", "--size", "8x6", "-o", tmp_path / "e.png")
    assert r.exit_code == 0
    assert r.stderr.splitlines()[0] == (f"note: {tmp_path / 'e.obj'}: unable to load materials from: "
                                        "evil\\x1b[31m.mtl (rendered without it)")


def test_a_default_output_name_has_no_control_characters(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    (tmp_path / "ball\n\x1b.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    r = run("render", "--from", crafted(tmp_path / "a.png", record(mesh=str(tmp_path / "ball\n\x1b.obj"),
                                                                  mesh_path=None)))
    assert r.exit_code == 0 and r.stdout == "ball___flat.png\n" and (tmp_path / "ball___flat.png").is_file()


def test_a_record_that_is_not_its_picture_s_size_is_refused_unless_size_is_given(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    tiny = crafted(tmp_path / "tiny.png", record(dict(size=[4000, 4000], ssaa=2)), size=(1, 1))
    _no_work(monkeypatch)  # refused before the mesh is loaded
    r = run("render", "--from", tiny)
    assert (r.exit_code, r.stderr) == (1, f"Error: --from {tiny}: its record asks for 4000x4000 but the image is "
                                          "1x1, so the record is not this picture's; give --size to render it "
                                          "anyway\n")
    monkeypatch.undo()
    r = run("render", "--from", tiny, "--size", "8x6", "--ssaa", "1", "-o", tmp_path / "ok.png")
    assert r.exit_code == 0 and Image.open(tmp_path / "ok.png").size == (8, 6)
