"""shade batch: inputs, outputs identical to render, the manifest, resuming."""
import json
import os
import shutil

import imageio.v3 as iio
import numpy as np
import pytest

import shade
from shade.batch import collect, output_name
from conftest import MESHES, run


def manifest(out):
    return [json.loads(line) for line in open(out / "manifest.jsonl")]


def test_inputs_are_files_folders_and_lists(tree, tmp_path):
    assert collect([tree]) == [str(tree / "bad.obj"), str(tree / "cube.obj"), str(tree / "sub" / "ball.obj")]
    (tmp_path / "list.txt").write_text("# two meshes\nin/cube.obj\n\nin/sub\n")
    assert collect([f"@{tmp_path / 'list.txt'}", tree / "cube.obj"]) == [str(tree / "cube.obj"),
                                                                         str(tree / "sub" / "ball.obj")]
    with pytest.raises(shade.ShadeError, match="^input not found: nope.obj$"):
        collect(["nope.obj"])
    assert output_name("{parent}_{stem}_{mode}.png", "a/b/c.obj", "flat") == "b_c_flat.png"
    with pytest.raises(shade.ShadeError, match=r"^bad --name '\{size\}.png'"):
        output_name("{size}.png", "c.obj", "flat")


@pytest.mark.parametrize("workers", ["2", "0"])
def test_images_equal_render_and_the_manifest_tells_what_happened(tree, tmp_path, workers):
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--mode", "flat", "--mode", "phong", "--size", "48x36", "--workers", workers, "-q")
    assert r.exit_code == 1  # bad.obj failed
    assert r.stdout.startswith("2 ok, 1 failed, 0 skipped (3 meshes) in ")
    records = {os.path.basename(m["input"]): m for m in manifest(out)}
    assert records["bad.obj"]["status"] == "failed" and "no triangle faces" in records["bad.obj"]["error"]
    assert records["ball.obj"]["status"] == "ok" and records["ball.obj"]["triangles"] == 80
    for name, mesh in (("cube", tree / "cube.obj"), ("ball", tree / "sub" / "ball.obj")):
        for mode in ("flat", "phong"):
            want = shade.render(mesh, mode=mode, size=(48, 36)).to_uint8()
            assert np.array_equal(iio.imread(out / f"{name}_{mode}.png"), want)
    meta = shade.metadata.read(out / "ball_phong.png")
    assert meta["mesh"] == str(tree / "sub" / "ball.obj") and meta["options"]["mode"] == "phong"


def test_a_rerun_skips_exactly_the_finished_meshes(tree, tmp_path):
    out = tmp_path / "out"
    args = ["batch", tree, "-o", out, "--size", "24x18", "--workers", "0", "-q"]
    assert run(*args).exit_code == 1
    r = run(*args)
    assert r.stdout.startswith("0 ok, 1 failed, 2 skipped")  # only the broken one is tried again
    old = os.path.getmtime(tree / "cube.obj") - 10
    os.utime(out / "cube_phong.png", (old, old))  # the image is older than its mesh now
    assert run(*args).stdout.startswith("1 ok, 1 failed, 1 skipped")
    other = ["batch", tree, "-o", out, "--size", "32x24", "--workers", "0", "-q"]  # other options: all again
    assert run(*other).stdout.startswith("2 ok, 1 failed, 0 skipped")
    assert run(*args, "--force").stdout.startswith("2 ok, 1 failed, 0 skipped")
    (tree / "bad.obj").unlink()
    r = run(*args)
    assert r.exit_code == 0 and r.stdout.startswith("0 ok, 0 failed, 2 skipped")


def test_the_resume_key_is_the_options_digest_and_ignores_what_does_not_change_the_pixels(tree, tmp_path):
    from shade.options import Options

    out = tmp_path / "out"
    args = ["batch", tree, "-o", out, "--size", "24x18", "--workers", "0", "-q", "--light", "point:1,2,3:1"]
    assert run(*args).stdout.startswith("2 ok, 1 failed, 0 skipped")
    want = Options(size=(24, 18), normals="mean", lights=[shade.PointLight((1, 2, 3))]).key(("phong",))
    assert {m["key"] for m in manifest(out)} == {want}
    # the same options, written otherwise or on another machine (threads, the cap): nothing to redo
    same = ["--light", "point:1.0,2,3:1,1,1", "--atten", "1,0,0", "--threads", "3", "--max-pixels", "100000"]
    assert run(*args[:-2], *same).stdout.startswith("0 ok, 1 failed, 2 skipped")
    assert run(*args, "--ks", "0.1").stdout.startswith("2 ok, 1 failed, 0 skipped")  # other options: all again
    meta = shade.metadata.read(out / "cube_phong.png")
    assert meta["options"] == dict(Options(size=(24, 18), normals="mean", lights=[shade.PointLight((1, 2, 3))],
                                           material=shade.Material(ks=0.1)).record())
    again = tmp_path / "again.png"
    assert run("render", "--from", out / "cube_phong.png", "-o", again).exit_code == 0
    assert np.array_equal(iio.imread(again), iio.imread(out / "cube_phong.png"))


def test_names_that_collide_are_refused(tree, tmp_path):
    shutil.copy(tree / "cube.obj", tree / "sub" / "cube.obj")
    r = run("batch", tree, "-o", tmp_path / "out", "--workers", "0")
    assert r.exit_code == 1 and "--name '{stem}_{mode}.png' gives" in r.stderr and "add {parent}" in r.stderr
    r = run("batch", tree, "-o", tmp_path / "out", "--workers", "0", "--name", "{parent}_{stem}.png", "-q")
    assert r.stdout.startswith("3 ok, 1 failed")


def dying_task(path, modes, kwargs, metadata=None):
    """A run_task that kills its worker: always for the mesh named in SHADE_TEST_ALWAYS, and the
    first time for the one in SHADE_TEST_ONCE (a marker file remembers)."""
    import shade.batch as b

    if path.endswith(os.environ.get("SHADE_TEST_ALWAYS", "?")):
        os._exit(3)
    marker = os.environ["SHADE_TEST_MARKER"]
    if path.endswith(os.environ.get("SHADE_TEST_ONCE", "?")) and not os.path.exists(marker):
        open(marker, "w").close()
        os._exit(3)
    return b.real_run_task(path, modes, kwargs, metadata)


@pytest.mark.parametrize("always, once", [("cube.obj", None), (None, "ball.obj")])
def test_a_worker_that_dies_is_retried_alone_then_recorded(tree, tmp_path, monkeypatch, always, once):
    """The pool's workers are forked, so they run dying_task: one that kills its process."""
    import shade.batch as b

    monkeypatch.setattr(b, "real_run_task", b.run_task, raising=False)
    monkeypatch.setattr(b, "run_task", dying_task)
    monkeypatch.setenv("SHADE_TEST_MARKER", str(tmp_path / "died-once"))
    for name, value in (("SHADE_TEST_ALWAYS", always), ("SHADE_TEST_ONCE", once)):
        if value:
            monkeypatch.setenv(name, value)
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--size", "24x18", "--workers", "2", "-q")
    records = {os.path.basename(m["input"]): m for m in manifest(out)}
    assert set(records) == {"bad.obj", "cube.obj", "ball.obj"}  # nothing lost
    assert "no triangle faces" in records["bad.obj"]["error"]  # failed for its own reason
    if always:
        assert records["cube.obj"]["status"] == "failed"
        assert records["cube.obj"]["error"] == "the worker process died (twice)"
        assert records["ball.obj"]["status"] == "ok" and (out / "ball_phong.png").exists()
        assert r.stdout.startswith("1 ok, 2 failed")
    else:
        assert records["ball.obj"]["status"] == records["cube.obj"]["status"] == "ok"
        assert (tmp_path / "died-once").exists() and r.stdout.startswith("2 ok, 1 failed")


def test_a_local_dask_cluster_gives_the_same_images(tree, tmp_path):
    pytest.importorskip("distributed")
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--mode", "gouraud", "--size", "32x24", "--scheduler", "local", "--workers", "2",
            "-q")
    assert r.exit_code == 1 and r.stdout.startswith("2 ok, 1 failed, 0 skipped"), r.output
    for name, mesh in (("cube", tree / "cube.obj"), ("ball", tree / "sub" / "ball.obj")):
        want = shade.render(mesh, mode="gouraud", size=(32, 24)).to_uint8()
        assert np.array_equal(iio.imread(out / f"{name}_gouraud.png"), want)
    records = {os.path.basename(m["input"]): m for m in manifest(out)}
    assert "no triangle faces" in records["bad.obj"]["error"]
    r = run("batch", tree, "-o", out, "--mode", "gouraud", "--size", "32x24", "--scheduler", "local", "-q")
    assert r.stdout.startswith("0 ok, 1 failed, 2 skipped")  # resuming works the same way


def test_the_contact_sheet_holds_every_image_and_says_what_failed(tree, tmp_path):
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--mode", "flat", "--mode", "phong", "--size", "80x60", "--workers", "0", "-q",
            "--sheet", out / "sheet.png")
    assert r.exit_code == 1 and str(out / "sheet.png") in r.stdout.split("\n")
    sheet = iio.imread(out / "sheet.png")
    label, gap = 2 * (11 + 3) + 4, 4  # two lines of label
    assert sheet.shape == (gap + 3 * (60 + label + gap), gap + 2 * (80 + gap), 3)  # 3 meshes x 2 modes
    # the rows follow the inputs: bad.obj, cube.obj, ball.obj; each cell is the image itself (80x60 fits)
    for row, name in ((1, "cube"), (2, "ball")):
        for col, mode in enumerate(("flat", "phong")):
            x, y = gap + col * (80 + gap), gap + row * (60 + label + gap)
            assert np.array_equal(sheet[y:y + 60, x:x + 80], iio.imread(out / f"{name}_{mode}.png"))
    failed = sheet[gap:gap + 60, gap:gap + 80]
    assert (failed == 20).all(axis=-1).mean() > 0.6 and (failed[..., 0] > 150).any()  # dark, with the red reason


def test_ctrl_c_leaves_only_finished_work(tree, tmp_path):
    """An interrupt mid-batch: every manifest line is whole, every image it names is complete."""
    import signal
    import subprocess
    import sys
    import time

    for k in range(30):
        shutil.copy(MESHES / "knot.obj", tree / f"k{k:02d}.obj")
    out = tmp_path / "out"
    shade_exe = os.path.join(os.path.dirname(sys.executable), "shade")
    # SIGINT as a terminal's Ctrl-C delivers it, even when this run's shell ignores it (a background job)
    p = subprocess.Popen([shade_exe, "batch", str(tree), "-o", str(out), "--size", "400x300", "--workers", "0"],
                         stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True,
                         preexec_fn=lambda: signal.signal(signal.SIGINT, signal.SIG_DFL))
    deadline = time.time() + 60
    while time.time() < deadline and not (out / "manifest.jsonl").exists():
        time.sleep(0.05)
    while time.time() < deadline and len((out / "manifest.jsonl").read_text().splitlines()) < 3:
        time.sleep(0.05)
    p.send_signal(signal.SIGINT)
    stdout, stderr = p.communicate(timeout=60)
    assert p.returncode == 130 and "interrupted:" in stderr and "rerun to go on" in stderr, (p.returncode, stderr[-2000:])
    lines = (out / "manifest.jsonl").read_text().splitlines()
    assert 3 <= len(lines) < 33
    for line in lines:
        r = json.loads(line)  # whole lines only
        for path in r.get("outputs", []):
            assert iio.imread(path).shape == (300, 400, 3)  # complete images
    assert not [f for f in os.listdir(out) if f.endswith(".part")]  # no temporary file left
    r = run("batch", tree, "-o", out, "--size", "400x300", "--workers", "0", "-q")
    done = sum(json.loads(line)["status"] == "ok" for line in lines)
    assert f"{32 - done} ok, 1 failed, {done} skipped" in r.stdout  # the rerun goes on where it stopped


def test_the_library_writes_each_result_and_its_manifest_line(tree, tmp_path):
    # shade.batch without the command: plan, run in this process, finish each result (images written,
    # one flushed JSON line each), and the contact sheet's rows read back from that manifest
    import shade.batch as b

    out = tmp_path / "out"
    out.mkdir()
    paths = b.collect([tree])
    options = shade.Options(size=(24, 18))
    tasks, skipped = b.plan(paths, str(out), ("flat", "phong"), "{stem}_{mode}.png", options)
    assert skipped == [] and [os.path.basename(t.path) for t in tasks] == ["bad.obj", "cube.obj", "ball.obj"]
    records = []
    with b.open_manifest(str(out)) as f:
        b.run(tasks, 0, on_result=lambda task, r: records.append(b.finish(task, r, f)))
    assert f.closed and [json.loads(line) for line in (out / "manifest.jsonl").read_text().splitlines()] == records
    bad, cube, ball = records
    assert bad["status"] == "failed" and "bad.obj" in bad["error"] and "outputs" not in bad
    assert cube["status"] == "ok" and cube["triangles"] == 12 and cube["key"] == tasks[1].key
    assert cube["outputs"] == [str(out / "cube_flat.png"), str(out / "cube_phong.png")]
    for path, sha, size in zip(cube["outputs"], cube["sha256"], cube["bytes"]):
        data = open(path, "rb").read()
        assert (b.digest(data), len(data)) == (sha, size)
    assert np.array_equal(iio.imread(out / "ball_phong.png"),
                          shade.render(tree / "sub" / "ball.obj", size=(24, 18)).to_uint8())
    rows = b.sheet_rows(paths, str(out), ("flat", "phong"), "{stem}_{mode}.png")
    assert rows[0] == (paths[0], None, bad["error"])
    assert rows[2] == (paths[2], {m: os.path.join(str(out), f"ball_{m}.png") for m in ("flat", "phong")}, None)
    assert b.plan(paths, str(out), ("flat", "phong"), "{stem}_{mode}.png", options)[1] == [cube, ball]  # done
