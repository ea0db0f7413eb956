"""shade batch with untrusted lists, names and signals (issue 12): outputs stay inside OUTDIR and are
checked before any work, @lists are bounded regular files, tasks have a time limit, SIGTERM and
SIGKILL leave no worker behind, one batch per OUTDIR, and Dask workers need no shared folder."""
import glob
import json
import os
import shutil
import signal
import subprocess
import sys
import tempfile
import textwrap
import time

import imageio.v3 as iio
import numpy as np
import pytest

import shade
import shade.batch as b
from shade.options import Options
from conftest import MESHES, run

linux = pytest.mark.skipif(not sys.platform.startswith("linux"), reason="uses /proc and fork")


def error_line(r, code=1):
    """The one `Error: ...` line of a run that failed with `code`, and no traceback."""
    lines = r.stderr.splitlines()
    assert r.exit_code == code and len(lines) == 1 and lines[0].startswith("Error: "), (r.exit_code, r.output)
    assert "Traceback" not in r.output
    return lines[0]


def records(out):
    return {os.path.basename(json.loads(line)["input"]): json.loads(line) for line in open(out / "manifest.jsonl")}


def pngs(folder):
    return sorted(str(p.relative_to(folder)) for p in folder.rglob("*.png"))


# ---- outputs: checked before any work, inside OUTDIR (item 4) -----------------------------------

def test_a_sheet_on_an_image_of_the_batch_is_refused_before_any_work(tree, tmp_path):
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--mode", "flat", "--mode", "phong", "--workers", "0", "--sheet",
            out / "cube_flat.png")
    assert error_line(r) == (f"Error: --sheet {out / 'cube_flat.png'} is the flat image of {tree / 'cube.obj'}; "
                             "choose another name")
    assert pngs(out) == [] and not (out / "manifest.jsonl").exists()  # nothing rendered
    with pytest.raises(shade.ShadeError, match="is an input; choose another name"):
        b.plan([str(tree / "cube.obj")], str(out), ["flat"], "{stem}.png", Options(), sheet=str(tree / "cube.obj"))
    with pytest.raises(shade.ShadeError, match="is the manifest; choose another name"):
        b.plan([str(tree / "cube.obj")], str(out), ["flat"], "{stem}.png", Options(), sheet=str(out / "manifest.jsonl"))


def test_a_rerun_does_not_trust_an_image_that_was_replaced(tree, tmp_path):
    out = tmp_path / "out"
    args = ["batch", tree, "-o", out, "--size", "24x18", "--workers", "0", "-q"]
    assert run(*args).stdout.startswith("2 ok, 1 failed, 0 skipped")
    good = (out / "cube_phong.png").read_bytes()
    iio.imwrite(out / "cube_phong.png", np.zeros((18, 24, 3), np.uint8))  # newer than the mesh, other pixels
    assert run(*args).stdout.startswith("1 ok, 1 failed, 1 skipped")  # cube is redone, ball trusted
    assert (out / "cube_phong.png").read_bytes() == good


def test_names_stay_inside_outdir_and_may_name_subfolders(tree, tmp_path):
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--workers", "0", "--name", "../x/{stem}.png")
    assert error_line(r) == (f"Error: --name '../x/{{stem}}.png' gives {out}/../x/bad.png for {tree / 'bad.obj'}, "
                             f"outside {out}; names must stay inside OUTDIR (subfolders of it are fine)")
    assert not (tmp_path / "x").exists() and not (out / "manifest.jsonl").exists()
    r = run("batch", tree, "-o", out, "--workers", "0", "--name", f"{tmp_path}/abs/{{stem}}.png")
    assert error_line(r) == f"Error: --name '{tmp_path}/abs/{{stem}}.png' is an absolute path; give a name inside OUTDIR"
    out.mkdir(exist_ok=True)
    os.symlink(tmp_path, out / "link")  # a subfolder that leads out of OUTDIR
    r = run("batch", tree, "-o", out, "--workers", "0", "--name", "link/{stem}.png")
    assert "outside" in error_line(r) and pngs(tmp_path) == []
    r = run("batch", tree, "-o", out, "--workers", "0", "--name", "{parent}/{stem}_{mode}.png", "--size", "24x18", "-q")
    assert r.exit_code == 1 and r.stdout.startswith("2 ok, 1 failed"), r.output
    assert pngs(out) == ["in/cube_phong.png", "sub/ball_phong.png"]  # subfolders are made
    assert records(out)["ball.obj"]["outputs"] == [str(out / "sub" / "ball_phong.png")]


# ---- @lists: regular files of bounded size (item 9) ---------------------------------------------

@pytest.fixture
def alarm():
    """Fail, instead of hanging, if the test's reads block (a FIFO opened for reading)."""
    def expire(signum, frame):
        raise TimeoutError("blocked")

    previous = signal.signal(signal.SIGALRM, expire)
    signal.alarm(20)
    yield
    signal.alarm(0)
    signal.signal(signal.SIGALRM, previous)


def test_lists_are_read_only_from_regular_files_of_bounded_size(tree, tmp_path, monkeypatch, alarm):
    fifo = tmp_path / "list.fifo"
    os.mkfifo(fifo)
    r = run("batch", f"@{fifo}", "-o", tmp_path / "out", "--workers", "0")
    assert error_line(r) == f"Error: the input list {fifo} is not a regular file"
    r = run("batch", "@/dev/zero", "-o", tmp_path / "out", "--workers", "0")
    assert error_line(r) == "Error: the input list /dev/zero is not a regular file"
    (tmp_path / "list.txt").write_text("in/cube.obj\n" * 100)  # 1200 bytes
    monkeypatch.setattr(b, "LIST_MAX_BYTES", 1024)
    r = run("batch", f"@{tmp_path / 'list.txt'}", "-o", tmp_path / "out", "--workers", "0")
    assert error_line(r) == (f"Error: the input list {tmp_path / 'list.txt'} is larger than 1024 bytes; "
                             "split it into several @lists")
    monkeypatch.setattr(b, "LIST_MAX_BYTES", 1200)
    assert b.collect([f"@{tmp_path / 'list.txt'}"]) == [str(tree / "cube.obj")]


# ---- a time limit per task (item 9) -------------------------------------------------------------

def hanging_task(path, modes, kwargs, metadata=None, files=None):
    """A run_task that hangs on c0.obj and takes 0.3 s for the others, noting each start (the
    pool's workers are forked, so they run this)."""
    with open(os.environ["SHADE_TEST_STARTS"], "a") as f:
        f.write(os.path.basename(path) + "\n")
    time.sleep(30 if path.endswith("c0.obj") else 0.3)
    return b.real_run_task(path, modes, kwargs, metadata, files)


@pytest.mark.parametrize("workers", ["2", "0"])
def test_a_task_past_its_time_limit_is_killed_and_recorded_and_the_batch_goes_on(tree, tmp_path, monkeypatch,
                                                                                 workers):
    for k in range(8):
        shutil.copy(MESHES / "cube.obj", tree / f"c{k}.obj")
    # warm up here: forked workers inherit the loaded kernels, so a real task takes milliseconds
    assert run("batch", tree / "cube.obj", "-o", tmp_path / "warm", "--size", "24x18", "--workers", "0").exit_code == 0
    monkeypatch.setattr(b, "real_run_task", b.run_task, raising=False)
    monkeypatch.setattr(b, "run_task", hanging_task)
    monkeypatch.setenv("SHADE_TEST_STARTS", str(tmp_path / "starts"))
    out = tmp_path / "out"
    r = run("batch", tree, "-o", out, "--size", "24x18", "--workers", workers, "--task-timeout", "1", "-q")
    assert r.stdout.startswith("9 ok, 2 failed, 0 skipped (11 meshes)"), r.output
    got = records(out)
    assert len(open(out / "manifest.jsonl").readlines()) == 11  # each mesh once
    assert got["c0.obj"] == dict(got["c0.obj"], status="failed", error="timed out after 1 s")
    assert "no triangle faces" in got["bad.obj"]["error"]
    assert all(got[n]["status"] == "ok" for n in got if n not in ("c0.obj", "bad.obj"))
    starts = (tmp_path / "starts").read_text().split()
    assert starts.count("c0.obj") == 1  # the hung task is not tried again
    if workers == "2":  # the other worker was busy when its pool was killed: that task ran again
        assert len(starts) > 11
    else:
        assert len(starts) == 11


# ---- output folder and scheduler errors (item 11) -----------------------------------------------

def test_an_outdir_that_cannot_be_made_or_written_is_one_error_line(tree, tmp_path, monkeypatch):
    (tmp_path / "file.txt").write_text("a file\n")
    r = run("batch", tree, "-o", tmp_path / "file.txt" / "out", "--workers", "0")
    assert error_line(r) == f"Error: cannot create the output folder {tmp_path / 'file.txt' / 'out'}: Not a directory"

    def refuse(path, *args, **kwargs):
        raise PermissionError(13, "Permission denied", path)

    monkeypatch.setattr(b.files, "open_own", refuse)  # as a folder we may not write in (tests run as root)
    r = run("batch", tree, "-o", tmp_path / "out", "--workers", "0")
    assert error_line(r) == f"Error: cannot write to the output folder {tmp_path / 'out'}: Permission denied"


def test_a_malformed_scheduler_address_is_one_error_line(tree, tmp_path):
    pytest.importorskip("distributed")
    r = run("batch", tree, "-o", tmp_path / "out", "--scheduler", "tcp://host:notaport")
    assert error_line(r).startswith("Error: bad --scheduler address 'tcp://host:notaport' (")
    assert error_line(r).endswith("); give tcp://HOST:PORT or local")


# ---- signals, and one batch per OUTDIR (item 12) ------------------------------------------------

HOOKED = textwrap.dedent("""\
    # shade's CLI with a slow task (SHADE_TEST_SLEEP) or a slow PNG write (SHADE_TEST_FLAG)
    import os, sys, time
    import shade.batch as b
    real = b.run_task
    def slow_task(*args):
        time.sleep(float(os.environ.get("SHADE_TEST_SLEEP", "0")))
        return real(*args)
    b.run_task = slow_task
    import imageio.v3 as iio
    real_write = iio.imwrite
    def slow_write(f, *args, **kwargs):
        if "SHADE_TEST_FLAG" in os.environ and hasattr(f, "write"):
            f.write(b"half a picture")
            f.flush()
            open(os.environ["SHADE_TEST_FLAG"], "w").close()
            time.sleep(30)
        return real_write(f, *args, **kwargs)
    iio.imwrite = slow_write
    from shade_cli.main import main
    sys.argv[0] = "shade"
    main()
""")


def hooked(tmp_path, *args, **env):
    script = tmp_path / "hooked_shade.py"
    script.write_text(HOOKED)
    return subprocess.Popen([sys.executable, str(script), *map(str, args)], stdout=subprocess.PIPE,
                            stderr=subprocess.PIPE, text=True, env={**os.environ, **env})


def children(pid):
    """The pids of the live (not zombie) processes whose parent is pid."""
    found = []
    for name in os.listdir("/proc"):
        try:
            fields = open(f"/proc/{name}/stat").read().rsplit(")", 1)[1].split()
        except (OSError, IndexError):
            continue
        if fields[1] == str(pid) and fields[0] != "Z":
            found.append(int(name))
    return found


def alive(pid):
    try:
        return open(f"/proc/{pid}/stat").read().rsplit(")", 1)[1].split()[0] != "Z"
    except OSError:
        return False


def wait_for(check, seconds=30):
    deadline = time.time() + seconds
    while time.time() < deadline:
        if check():
            return True
        time.sleep(0.05)
    return False


def many(tree, n):
    for k in range(n):
        shutil.copy(MESHES / "cube.obj", tree / f"c{k:02d}.obj")


@linux
def test_sigterm_stops_a_batch_like_ctrl_c_and_a_second_batch_is_refused_meanwhile(tree, tmp_path):
    many(tree, 20)
    out = tmp_path / "out"
    p = hooked(tmp_path, "batch", tree, "-o", out, "--size", "24x18", "--workers", "2", SHADE_TEST_SLEEP="0.4")
    try:
        assert wait_for(lambda: (out / "manifest.jsonl").exists() and
                        len((out / "manifest.jsonl").read_text().splitlines()) >= 2)
        r = run("batch", tree, "-o", out, "--workers", "0")  # a second batch into the same OUTDIR
        assert error_line(r) == (f"Error: another shade batch (pid {p.pid}) is writing to {out}; wait for it to "
                                 "finish, or choose another -o")
        workers = children(p.pid)
        assert len(workers) == 2
        p.send_signal(signal.SIGTERM)
        stdout, stderr = p.communicate(timeout=30)
    finally:
        p.kill()
    assert p.returncode == 143 and stderr.splitlines()[-1] == "Error: terminated", stderr
    assert "interrupted:" in stderr and "Traceback" not in stderr
    assert not [w for w in workers if alive(w)]  # no worker left
    for line in (out / "manifest.jsonl").read_text().splitlines():
        json.loads(line)  # whole lines
    assert not [f for f in os.listdir(out) if f.endswith(".part")]
    r = run("batch", tree, "-o", out, "--size", "24x18", "--workers", "0", "-q")  # the lock went with it
    assert r.exit_code == 1 and ", 1 failed, " in r.stdout


@linux
def test_workers_die_with_a_batch_that_is_killed(tree, tmp_path):
    many(tree, 20)
    out = tmp_path / "out"
    p = hooked(tmp_path, "batch", tree, "-o", out, "--size", "24x18", "--workers", "2", SHADE_TEST_SLEEP="0.4")
    try:
        assert wait_for(lambda: (out / "manifest.jsonl").exists() and len(children(p.pid)) == 2)
        workers = children(p.pid)
        p.kill()
        p.communicate(timeout=30)
        assert wait_for(lambda: not [w for w in workers if alive(w)], seconds=5), "workers outlived the batch"
    finally:
        p.kill()


@linux
def test_sigterm_while_render_writes_leaves_no_temporary_file(tmp_path):
    flag = tmp_path / "writing"
    p = hooked(tmp_path, "render", "cube", "--size", "32x24", "-o", tmp_path / "cube.png", SHADE_TEST_FLAG=str(flag))
    try:
        assert wait_for(flag.exists, seconds=60)
        assert [f for f in os.listdir(tmp_path) if f.endswith(".part")]  # caught mid-write
        p.send_signal(signal.SIGTERM)
        stdout, stderr = p.communicate(timeout=30)
    finally:
        p.kill()
    assert p.returncode == 143 and stderr == "Error: terminated\n" and stdout == ""
    assert sorted(os.listdir(tmp_path)) == ["hooked_shade.py", "writing"]  # no .part, no cube.png


# ---- Dask workers that cannot see the client's files (item 15) ----------------------------------

def test_a_bundle_holds_the_mesh_and_its_companions_and_unpacks_only_inside_its_folder(tmp_path, alarm):
    src = tmp_path / "src"
    (src / "maps").mkdir(parents=True)
    shutil.copy(MESHES / "checker_cube.obj", src / "m.obj")
    (src / "m.obj").write_text((src / "m.obj").read_text().replace("mtllib checker_cube.mtl", "mtllib mats.mtl"))
    (src / "mats.mtl").write_text("newmtl checker\nKd 1 1 1\nmap_Kd maps/checker.png\nnewmtl b\nmap_Kd fifo.png\n"
                                  "newmtl c\nmap_Kd ../outside.png\n")
    shutil.copy(MESHES / "checker.png", src / "maps" / "checker.png")
    os.mkfifo(src / "fifo.png")  # never opened for reading: it would block
    (tmp_path / "outside.png").write_bytes(b"not yours")
    files = b.bundle(str(src / "m.obj"))
    assert list(files) == ["m.obj", "mats.mtl", "maps/checker.png"]
    assert files["maps/checker.png"] == (MESHES / "checker.png").read_bytes()
    with pytest.raises(shade.ShadeError, match=r"^.*m\.obj and its companion files are over 1048 bytes, too much"):
        b.bundle(str(src / "m.obj"), limit=1048)
    task = tmp_path / "task"
    task.mkdir()
    assert b.unpack(files, str(task)) == str(task / "m.obj")
    assert (task / "maps" / "checker.png").read_bytes() == files["maps/checker.png"]
    for name in ("../evil.png", "/tmp/evil.png", "a/../../evil.png"):
        with pytest.raises(shade.ShadeError, match="outside the task's folder"):
            b.unpack({"m.obj": b"", name: b"x"}, str(task))
    assert not (tmp_path / "evil.png").exists() and sorted(os.listdir(task)) == ["m.obj", "maps", "mats.mtl"]


@pytest.fixture
def dask_cluster(tmp_path):
    """A scheduler and one worker, started in an empty folder of their own."""
    pytest.importorskip("distributed")
    dask = os.path.join(os.path.dirname(sys.executable), "dask")
    home = tmp_path / "elsewhere"
    home.mkdir()
    info = home / "scheduler.json"
    procs = [subprocess.Popen([dask, "scheduler", "--host", "127.0.0.1", "--port", "0", "--no-dashboard",
                               "--scheduler-file", str(info)], cwd=home, stdout=subprocess.DEVNULL,
                              stderr=subprocess.DEVNULL)]
    procs.append(subprocess.Popen([dask, "worker", "--scheduler-file", str(info), "--nthreads", "1", "--no-nanny",
                                   "--no-dashboard", "--local-directory", str(home)], cwd=home,
                                  stdout=subprocess.DEVNULL, stderr=subprocess.DEVNULL))
    try:
        assert wait_for(info.exists, seconds=60)
        address = json.loads(info.read_text())["address"]
        from distributed import Client

        with Client(address, timeout=30) as c:
            c.wait_for_workers(1, timeout=60)
        yield address
    finally:
        for p in procs:  # single processes (no nanny): nothing is left behind
            p.kill()
            p.wait()


def test_dask_workers_need_no_shared_folder(tmp_path, monkeypatch, dask_cluster):
    client = tmp_path / "client"
    (client / "meshes").mkdir(parents=True)
    for name in ("checker_cube.obj", "checker_cube.mtl", "checker.png", "knot.obj"):
        shutil.copy(MESHES / name, client / "meshes" / name)
    monkeypatch.chdir(client)  # relative inputs: the workers' folder has no meshes/
    before = set(glob.glob(os.path.join(tempfile.gettempdir(), "shade-task-*")))
    r = run("batch", "meshes", "-o", "out", "--mode", "phong", "--size", "48x36", "--scheduler", dask_cluster, "-q")
    assert r.exit_code == 0 and r.stdout.startswith("2 ok, 0 failed"), r.output
    for name in ("checker_cube", "knot"):
        want = shade.render(client / "meshes" / f"{name}.obj", mode="phong", size=(48, 36)).to_uint8()
        assert np.array_equal(iio.imread(client / "out" / f"{name}_phong.png"), want), name  # textured too
    meta = shade.metadata.read(client / "out" / "checker_cube_phong.png")
    assert meta["mesh"] == "meshes/checker_cube.obj" and meta["mesh_path"] == str(client / "meshes" / "checker_cube.obj")
    assert set(glob.glob(os.path.join(tempfile.gettempdir(), "shade-task-*"))) <= before  # cleaned up


def test_a_dask_task_past_its_time_limit_is_recorded_and_the_others_wait_their_turn(tree, tmp_path, monkeypatch):
    """One worker thread: the hung task's neighbours wait behind it, and their clocks start only
    when the worker starts them. (An in-process cluster, so the workers run the patched task.)"""
    distributed = pytest.importorskip("distributed")
    assert b.run_task(str(tree / "cube.obj"), ["flat"], Options(size=(24, 18)))["status"] == "ok"  # kernels loaded
    monkeypatch.setattr(b, "real_run_task", b.run_task, raising=False)
    monkeypatch.setattr(b, "run_task", lambda path, *args: time.sleep(4) if path.endswith("ball.obj") else
                        b.real_run_task(path, *args))
    for k in range(2):
        shutil.copy(MESHES / "cube.obj", tree / "sub" / f"z{k}.obj")  # after ball.obj: they wait behind it
    paths = b.collect([tree])
    tasks, _ = b.plan(paths, str(tmp_path / "out"), ["flat"], "{stem}.png", Options(size=(24, 18)))
    got = {}
    with distributed.LocalCluster(n_workers=1, threads_per_worker=1, processes=False, dashboard_address=None) as c:
        b.run_dask(tasks, c.scheduler_address, lambda task, r: got.setdefault(os.path.basename(task.path), r),
                   timeout=1.5)
    assert got["ball.obj"] == dict(status="failed", error="timed out after 1.5 s", seconds=1.5)
    assert [got[n]["status"] for n in ("cube.obj", "z0.obj", "z1.obj")] == ["ok"] * 3, got
    assert "no triangle faces" in got["bad.obj"]["error"]


def test_a_gltf_task_carries_its_buffers_and_renders_where_the_files_are_gone(tmp_path):
    import trimesh

    src = tmp_path / "src"
    (src / "bin").mkdir(parents=True)
    files = trimesh.exchange.gltf.export_gltf(trimesh.Scene(trimesh.creation.icosphere(1)))
    tree = json.loads(files.pop("model.gltf"))
    for k, buffer in enumerate(tree["buffers"]):
        buffer["uri"] = f"bin/{buffer['uri']}"  # in a subfolder
        (src / buffer["uri"]).write_bytes(files[f"gltf_buffer_{k}.bin"])
    (src / "ball.gltf").write_text(json.dumps(tree))
    want = b.run_task(str(src / "ball.gltf"), ["gouraud"], Options(size=(32, 24)), None)
    shipped = b.bundle(str(src / "ball.gltf"))
    assert sorted(shipped) == ["ball.gltf", "bin/gltf_buffer_0.bin", "bin/gltf_buffer_1.bin"]
    shutil.move(src, tmp_path / "moved")  # what the worker gets is all it has
    got = b.run_task(str(src / "ball.gltf"), ["gouraud"], Options(size=(32, 24)), None, shipped)
    assert got["status"] == "ok" and got["triangles"] == want["triangles"] == 80 and got["images"] == want["images"]
    broken = b.run_task(str(src / "ball.gltf"), ["gouraud"], Options(size=(32, 24)), None, {"ball.gltf": b"{}"})
    assert broken["status"] == "failed" and str(src / "ball.gltf") in broken["error"]  # the client's name
    assert "shade-task-" not in broken["error"]


# ---- the manifest: a regular file; the sheet shows only the images the batch named -------------

def test_a_manifest_that_is_a_fifo_is_refused_without_waiting(tree, tmp_path):
    out = tmp_path / "out"
    out.mkdir()
    os.mkfifo(out / "manifest.jsonl")
    r = run("batch", tree / "cube.obj", "-o", out, "--workers", "0", "-q")  # the old code blocked in open()
    assert error_line(r) == (f"Error: cannot read the manifest {out / 'manifest.jsonl'}: {out / 'manifest.jsonl'} "
                             "is not a regular file (a FIFO, device or socket?); remove it or choose another -o")
    r = run("batch", tree / "cube.obj", "-o", out, "--workers", "0", "-q", "--force")  # --force reads no manifest
    assert error_line(r) == (f"Error: the manifest {out / 'manifest.jsonl'} is a symbolic link, a FIFO or a device, "
                             "not a file shade made; remove it or choose another -o")
    assert pngs(out) == []


@pytest.mark.parametrize("name", ["manifest.jsonl", ".shade-batch.lock"])
def test_a_symlink_planted_in_outdir_is_never_written_through(tree, tmp_path, name):
    out = tmp_path / "out"
    out.mkdir()
    victim = tmp_path / "victim"
    victim.write_text("precious\n")
    os.symlink(victim, out / name)  # as a git checkout or an unpacked tarball can hold it
    r = run("batch", tree / "cube.obj", "-o", out, "--workers", "0", "-q")
    what = "manifest" if name == "manifest.jsonl" else "lock file"
    line = error_line(r)
    assert line.endswith("is a symbolic link, a FIFO or a device, not a file shade made; remove it or choose another -o")
    assert line.startswith(f"Error: cannot read the manifest {out / name}: " if what == "manifest" else
                           f"Error: the lock file {out / name} ")
    assert victim.read_text() == "precious\n" and pngs(out) == []


def test_the_sheet_shows_the_batch_s_own_images_never_paths_from_the_manifest(tree, tmp_path):
    out = tmp_path / "out"
    args = ["batch", tree / "cube.obj", "-o", out, "--size", "24x18", "--workers", "0", "-q",
            "--sheet", tmp_path / "sheet.png"]
    assert run(*args).exit_code == 0
    honest = iio.imread(tmp_path / "sheet.png")
    secret = tmp_path / "elsewhere.png"  # an image outside OUTDIR that a crafted manifest line names
    iio.imwrite(secret, np.full((18, 24, 3), 255, np.uint8))
    line = json.loads((out / "manifest.jsonl").read_text().splitlines()[-1])
    with open(out / "manifest.jsonl", "a") as f:
        f.write(json.dumps(dict(line, outputs=[str(secret)])) + "\n")
    assert run(*args).exit_code == 0  # the mesh is done (its image holds its bytes): skipped, sheet again
    assert np.array_equal(iio.imread(tmp_path / "sheet.png"), honest)


# ---- review 2: a rerun never reads a planted image whole --------------------------------------------

def test_a_rerun_checks_sizes_never_follows_links_and_hashes_in_chunks(tree, tmp_path):
    import tracemalloc

    out = tmp_path / "out"
    args = ["batch", tree, "-o", out, "--size", "24x18", "--workers", "0", "-q"]
    assert run(*args).stdout.startswith("2 ok, 1 failed, 0 skipped")
    image = out / "cube_phong.png"
    good, record = image.read_bytes(), records(out)["cube.obj"]
    assert record["bytes"] == [len(good)]
    # a link (inside OUTDIR) to a copy of the very bytes is not trusted: redone, and a file again
    (out / "copy.png").write_bytes(good)
    image.unlink()
    image.symlink_to(out / "copy.png")
    assert run(*args).stdout.startswith("1 ok, 1 failed, 1 skipped")
    assert not image.is_symlink() and image.read_bytes() == good
    # a sparse image of another size is refused from its size, unread
    with open(image, "r+b") as f:
        f.truncate(1536 << 20)
    tracemalloc.start()
    try:
        t = time.perf_counter()
        assert not b._same(str(image), record["sha256"][0], record["bytes"][0])
        assert time.perf_counter() - t < 0.5
        # a record without sizes (an older shade): read in chunks, never whole
        with open(image, "r+b") as f:
            f.truncate(64 << 20)
        assert not b._same(str(image), record["sha256"][0])
        assert tracemalloc.get_traced_memory()[1] < 8 << 20
    finally:
        tracemalloc.stop()
    image.write_bytes(good)
    assert b._same(str(image), record["sha256"][0]) and b._same(str(image), record["sha256"][0], len(good))
