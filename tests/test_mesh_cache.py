"""The parsed-mesh cache (shade/meshcache.py): a hit gives the loader's arrays bit for bit, the
limits a caller sets hold on a hit, a corrupt entry is ignored, a changed file or a mesh with
companion files is read again. Each test has its own cache folder (SHADE_MESH_CACHE=FOLDER)."""
import os
import shutil
import subprocess
import sys
import time

import numpy as np
import pytest

import shade
import shade.loaders
import shade.meshcache as meshcache
from shade.errors import ShadeError
from conftest import MESHES, write_obj

FIELDS = ("vertices", "faces", "face_normals", "vertex_normals", "position_id")


@pytest.fixture
def cache(tmp_path, monkeypatch):
    folder = tmp_path / "cache"
    monkeypatch.setenv("SHADE_MESH_CACHE", str(folder))
    return folder


@pytest.fixture
def knot(tmp_path):
    path = tmp_path / "knot.obj"
    shutil.copy(MESHES / "knot.obj", path)
    return path


@pytest.fixture
def no_trimesh(monkeypatch):
    """Make every trimesh read fail: what loads now comes from the cache."""
    def refuse(*a, **k):
        raise AssertionError("the loader ran")

    def arm():
        monkeypatch.setattr(shade.loaders, "read", refuse)
    return arm


def entries(folder):
    return sorted(folder.glob("*.npz")) if folder.exists() else []


def same_mesh(a, b):
    for k in FIELDS:
        x, y = getattr(a, k), getattr(b, k)
        assert (x is None) == (y is None), k
        if x is not None:
            assert x.dtype == y.dtype and x.shape == y.shape and x.tobytes() == y.tobytes(), k
    assert (a.name, a.normals, a.notes, a.materials) == (b.name, b.normals, b.notes, b.materials)
    assert a.bounds.tobytes() == b.bounds.tobytes()
    assert a.diagnostics == b.diagnostics


@pytest.mark.parametrize("normals", ["mean", "angle"])
def test_a_hit_gives_the_loader_s_arrays_and_pixels(cache, knot, no_trimesh, normals):
    miss = shade.load_mesh(knot, normals=normals)
    assert len(entries(cache)) == 1
    no_trimesh()
    hit = shade.load_mesh(knot, normals=normals)
    same_mesh(miss, hit)
    a, b = (shade.render(m, size=(96, 72), threads=2).to_uint8() for m in (miss, hit))
    assert a.tobytes() == b.tobytes()


def test_each_normals_method_has_its_own_entry(cache, knot):
    mean, area = shade.load_mesh(knot), shade.load_mesh(knot, normals="area")
    assert len(entries(cache)) == 2 and mean.vertex_normals.tobytes() != area.vertex_normals.tobytes()
    same_mesh(area, shade.load_mesh(knot, normals="area"))


def test_max_faces_is_checked_on_a_hit(cache, knot, no_trimesh):
    faces = len(shade.load_mesh(knot).faces)
    no_trimesh()
    with pytest.raises(ShadeError) as e:
        shade.load_mesh(knot, max_faces=faces - 1)
    assert str(e.value) == (f"{knot} has {faces} faces, over the budget of {faces - 1}; raise it (--max-faces "
                            f"{faces}, or max_faces= in Python) to render it anyway")
    assert len(shade.load_mesh(knot, max_faces=faces).faces) == faces


def test_the_cli_s_max_faces_holds_on_a_hit(cache, knot, tmp_path):
    env = dict(os.environ, SHADE_MESH_CACHE=str(cache))
    code = "from shade_cli.main import main; main()"
    ok = subprocess.run([sys.executable, "-c", code, "render", str(knot), "--size", "32x24", "-o", "a.png"],
                        capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert ok.returncode == 0, ok.stderr
    assert len(entries(cache)) == 1
    refused = subprocess.run([sys.executable, "-c", code, "render", str(knot), "--max-faces", "10", "-o", "b.png"],
                             capture_output=True, text=True, env=env, cwd=tmp_path, timeout=300)
    assert refused.returncode == 1 and not (tmp_path / "b.png").exists()
    assert refused.stderr.startswith(f"Error: {knot} has ") and "over the budget of 10" in refused.stderr


def test_the_unpacking_limit_is_part_of_the_key(cache, knot):
    shade.load_mesh(knot)
    shade.load_mesh(knot, max_unpacked=12345)
    assert len(entries(cache)) == 2


@pytest.mark.parametrize("damage", ["garbage", "truncated", "empty", "faces out of range", "nan vertices",
                                    "wrong dtype", "no digest"])
def test_a_corrupt_entry_is_ignored_and_replaced(cache, knot, damage):
    good = shade.load_mesh(knot)
    (entry,) = entries(cache)
    data = entry.read_bytes()
    if damage == "garbage":
        entry.write_bytes(os.urandom(len(data)))
    elif damage == "truncated":
        entry.write_bytes(data[: len(data) // 2])
    elif damage == "empty":
        entry.write_bytes(b"")
    else:
        with np.load(entry) as z:
            a = {k: z[k] for k in z.files}
        if damage == "faces out of range":
            a["faces"] = a["faces"].copy()
            a["faces"][5, 1] = len(a["vertices"]) + 7
        elif damage == "nan vertices":
            a["vertices"] = a["vertices"].copy()
            a["vertices"][3, 0] = np.nan
        elif damage == "wrong dtype":
            a["faces"] = a["faces"].astype(np.int32)
        else:
            del a["digest"]
        with open(entry, "wb") as f:
            np.savez(f, **a)
    again = shade.load_mesh(knot)
    same_mesh(good, again)
    same_mesh(good, shade.load_mesh(knot))  # the entry was written again, whole
    assert entries(cache) == [entry] and entry.read_bytes() != b""


def test_a_pickled_entry_is_not_unpickled(cache, knot, monkeypatch):
    shade.load_mesh(knot)
    (entry,) = entries(cache)
    with np.load(entry) as z:
        a = {k: z[k] for k in z.files}
    a["notes"] = np.array([object()], dtype=object)
    with open(entry, "wb") as f:
        np.savez(f, **a)
    import pickle

    monkeypatch.setattr(pickle, "loads", lambda *x, **k: pytest.fail("unpickled"))
    assert shade.load_mesh(knot).notes == ()


def test_a_changed_file_is_read_again(cache, tmp_path):
    path = write_obj(tmp_path / "t.obj", [[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]])
    first = shade.load_mesh(path)
    st = os.stat(path)
    text = path.read_text().replace("v 1 0 0", "v 2 0 0")  # the same size: only the bytes tell
    path.write_text(text)
    os.utime(path, ns=(st.st_atime_ns, st.st_mtime_ns))
    assert os.stat(path).st_size == st.st_size
    second = shade.load_mesh(path)
    assert first.vertices[1, 0] == 1.0 and second.vertices[1, 0] == 2.0


def test_a_mesh_with_companion_files_is_not_cached(cache, tmp_path):
    for name in ("checker_cube.obj", "checker_cube.mtl", "checker.png"):
        shutil.copy(MESHES / name, tmp_path / name)
    shade.load_mesh(tmp_path / "checker_cube.obj")
    (tmp_path / "lonely.obj").write_text("mtllib missing.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    shade.load_mesh(tmp_path / "lonely.obj")  # asks for an MTL that is not there: adding it later must count
    assert entries(cache) == []


def test_shapes_and_trimesh_objects_are_not_cached(cache):
    import trimesh

    shade.load_mesh("sphere:2")
    shade.load_mesh(trimesh.creation.box())
    assert entries(cache) == []


def test_the_cache_can_be_turned_off(tmp_path, knot, monkeypatch):
    monkeypatch.setenv("SHADE_MESH_CACHE", "0")
    assert meshcache.folder() is None
    shade.load_mesh(knot)
    assert not any(tmp_path.rglob("*.npz"))


def test_the_default_folder_is_beside_the_kernels(tmp_path, monkeypatch):
    monkeypatch.delenv("SHADE_MESH_CACHE", raising=False)
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path / "numba"))
    assert meshcache.folder() == str(tmp_path / "numba" / "meshes")
    monkeypatch.delenv("NUMBA_CACHE_DIR")
    monkeypatch.setenv("XDG_CACHE_HOME", str(tmp_path / "xdg"))
    assert meshcache.folder() == str(tmp_path / "xdg" / "shade" / "meshes")


@pytest.mark.skipif(not hasattr(os, "geteuid"), reason="POSIX owners and modes")
def test_a_folder_others_can_write_is_not_used(tmp_path, monkeypatch, knot):
    shared = tmp_path / "shared"
    shared.mkdir(mode=0o777)
    os.chmod(shared, 0o777)
    monkeypatch.setenv("SHADE_MESH_CACHE", str(shared))
    assert meshcache.folder() is None
    shade.load_mesh(knot)
    assert entries(shared) == []
    monkeypatch.setenv("SHADE_MESH_CACHE", str(tmp_path / "own"))
    assert meshcache.folder() == str(tmp_path / "own") and (os.stat(tmp_path / "own").st_mode & 0o777) == 0o700


def test_the_folder_is_bounded(tmp_path):
    for k in range(5):
        (tmp_path / f"{k}.npz").write_bytes(b"x" * 100)
        os.utime(tmp_path / f"{k}.npz", ns=(k * 10**9, k * 10**9))
    (tmp_path / "other.txt").write_bytes(b"y" * 1000)
    for name, age in ((".1.npz.abc.part", 7200), (".2.npz.def.part", 60)):  # killed writes, old and recent
        (tmp_path / name).write_bytes(b"z")
        os.utime(tmp_path / name, (time.time() - age,) * 2)
    meshcache.prune(str(tmp_path), limit=350)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".2.npz.def.part", "2.npz", "3.npz", "4.npz", "other.txt"]
    meshcache.prune(str(tmp_path), count=2)
    assert sorted(p.name for p in tmp_path.iterdir()) == [".2.npz.def.part", "3.npz", "4.npz", "other.txt"]
