"""Mesh files from strangers (issue 12, items 5, 6, 11 and 13): FIFOs and devices never block,
archives unpack under a limit, headers are checked against the file's size, NaN vertices are
numbered as the file numbers them, and what trimesh misreads is read (bare-CR PLY headers, PLY
triangle strips, binary OFF, 1.#IND numbers) or refused saying what is there.

Every input is made here in tmp_path; limits are set small, so nothing big is ever built."""
import bz2
import io
import os
import struct
import tarfile
import threading
import tracemalloc
import warnings
import zipfile

import numpy as np
import pytest
import trimesh
from click.testing import CliRunner

import shade
from shade import ShadeError
from shade_cli.main import cli

TRI = "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n"
MB = 1 << 20


def within(seconds, fn, fifos=()):
    """fn() in a daemon thread; fail if it is still running after `seconds` (then open the write
    end of each FIFO, so that a reader blocked on one returns and the thread ends)."""
    out = {}

    def target():
        try:
            out["value"] = fn()
        except BaseException as exc:  # handed to the test
            out["error"] = exc

    t = threading.Thread(target=target, daemon=True)
    t.start()
    t.join(seconds)
    if t.is_alive():
        for fifo in fifos:
            try:
                os.close(os.open(fifo, os.O_WRONLY | os.O_NONBLOCK))
            except OSError:
                pass
        t.join(10)
        pytest.fail(f"still running after {seconds} s: blocked on a FIFO or device")
    if "error" in out:
        raise out["error"]
    return out["value"]


def error_line(*args, env=None):
    """Run the CLI, expect exit 1 and exactly one `Error: ...` line; return it."""
    r = CliRunner(env=env).invoke(cli, [str(a) for a in args])
    lines = r.stderr.splitlines()
    assert r.exit_code == 1 and len(lines) == 1 and lines[0].startswith("Error: "), r.output
    assert "Traceback" not in r.output and r.stdout == ""
    return lines[0]


def peak_bytes(fn):
    """(what fn raised or returned, the peak of Python's allocations while it ran)."""
    tracemalloc.start()
    try:
        try:
            result = fn()
        except ShadeError as exc:
            result = exc
        return result, tracemalloc.get_traced_memory()[1]
    finally:
        tracemalloc.stop()


# ---- 5. FIFOs and devices --------------------------------------------------------------------------

def test_a_fifo_or_a_device_as_the_mesh_is_refused_at_once(tmp_path):
    fifo = tmp_path / "pipe.obj"
    os.mkfifo(fifo)
    for path in (fifo, "/dev/zero"):
        line = within(20, lambda: error_line("render", path, "-o", tmp_path / "x.png"), [fifo])
        assert line == f"Error: {path} is not a regular file (a FIFO, device or socket?); give shade a mesh file"
    assert not (tmp_path / "x.png").exists()


def test_fifo_companions_are_refused_never_waited_for(tmp_path):
    os.mkfifo(tmp_path / "pipe.mtl")
    os.mkfifo(tmp_path / "pipe.png")
    os.symlink("/dev/zero", tmp_path / "zero.mtl")  # a link inside the folder to a device
    fifos = [tmp_path / "pipe.mtl", tmp_path / "pipe.png"]
    (tmp_path / "m.obj").write_text("mtllib pipe.mtl\nusemtl m\n" + TRI)
    (tmp_path / "z.obj").write_text("mtllib zero.mtl\nusemtl m\n" + TRI)
    (tmp_path / "t.mtl").write_text("newmtl m\nKd 1 0 0\nmap_Kd pipe.png\n")
    (tmp_path / "t.obj").write_text("mtllib t.mtl\nusemtl m\nv 0 0 0\nv 1 0 0\nv 0 1 0\n"
                                    "vt 0 0\nvt 1 0\nvt 0 1\nf 1/1 2/2 3/3\n")
    for name, note in (("m.obj", "unable to load materials from: pipe.mtl"),
                       ("z.obj", "unable to load materials from: zero.mtl"), ("t.obj", "failed to load image")):
        mesh = within(20, lambda: shade.load_mesh(tmp_path / name), fifos)
        assert note in mesh.notes and len(mesh.faces) == 1 and mesh.uv is None  # rendered without it
        r = within(20, lambda: CliRunner().invoke(cli, ["render", str(tmp_path / name), "--size", "8x6", "-v",
                                                        "-o", str(tmp_path / "o.png")]), fifos)
        assert r.exit_code == 0 and f"note: {tmp_path / name}: {note} (rendered without it)" in r.stderr


def test_a_gltf_buffer_that_is_a_fifo_or_a_device_is_one_clear_error(tmp_path):
    trimesh.creation.box().export(tmp_path / "box.gltf")
    gltf = (tmp_path / "box.gltf").read_text()
    assert '"gltf_buffer_0.bin"' in gltf
    os.mkfifo(tmp_path / "pipe.bin")
    os.symlink("/dev/zero", tmp_path / "zero.bin")
    for buffer, why in (("pipe.bin", "pipe.bin (named by the mesh) is not a regular file (a FIFO, device or socket?)"),
                        ("zero.bin", "zero.bin (named by the mesh) is outside the mesh's folder; shade reads "
                                     "companion files only from the mesh's folder and below"),  # a link out
                        ("/dev/zero", "/dev/zero (named by the mesh) is outside the mesh's folder; shade reads "
                                      "companion files only from the mesh's folder and below")):
        path = tmp_path / f"{buffer.replace('/', '_')}.gltf"
        path.write_text(gltf.replace("gltf_buffer_0.bin", buffer))
        line = within(20, lambda: error_line("render", path, "-o", tmp_path / "x.png"), [tmp_path / "pipe.bin"])
        assert line == f"Error: cannot read mesh {path}: {why}"
    assert len(shade.load_mesh(tmp_path / "box.gltf").faces) == 12  # the real buffers still load
    size = (tmp_path / "gltf_buffer_0.bin").stat().st_size
    assert str(pytest.raises(ShadeError, shade.load_mesh, tmp_path / "box.gltf", max_unpacked=size - 1).value) == (
        f"gltf_buffer_0.bin (named by the mesh) is more than {size - 1} bytes, the limit for a mesh's data; if you "
        "trust the file, raise it with the environment variable SHADE_MAX_UNPACKED=BYTES (max_unpacked= in Python)")


def test_companions_count_in_the_limit(tmp_path):
    (tmp_path / "t.mtl").write_text("newmtl m\nKd 1 0 0\n" + "# padding\n" * 1000)
    (tmp_path / "m.obj").write_text("mtllib t.mtl\nusemtl m\n" + TRI)
    assert shade.load_mesh(tmp_path / "m.obj").materials[0].kd == (1.0, 0.0, 0.0)
    small = shade.load_mesh(tmp_path / "m.obj", max_unpacked=1000)  # the MTL is 10 kB
    assert small.materials == () and "unable to load materials from: t.mtl" in small.notes


# ---- 6. archives ----------------------------------------------------------------------------------

def zeros(f, n):
    """Write n zero bytes to f, a megabyte at a time."""
    for k in range(0, n, MB):
        f.write(bytes(min(MB, n - k)))


def zip_bomb(path, n=50 * MB, name="bomb.obj"):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("tri.obj", TRI)
        with z.open(name, "w") as f:
            zeros(f, n)
    return path


class Zeros(io.RawIOBase):
    def readinto(self, b):
        b[:] = bytes(len(b))
        return len(b)


def limit_error(path, limit, human):
    return (f"the archive {path} unpacks to more than {limit} bytes ({human}), the limit for a mesh's data; if you "
            "trust the file, raise it with the environment variable SHADE_MAX_UNPACKED=BYTES (max_unpacked= in Python)")


def test_a_zip_bomb_stops_at_the_limit(tmp_path):
    bomb = zip_bomb(tmp_path / "bomb.zip")
    assert bomb.stat().st_size < 100_000
    error, peak = peak_bytes(lambda: shade.load_mesh(bomb, max_unpacked=MB))
    assert isinstance(error, ShadeError) and str(error) == limit_error(bomb, MB, "1 MiB")
    assert peak < 8 * MB  # the 50 MB member is never unpacked
    line = error_line("render", bomb, "-o", tmp_path / "x.png", env={"SHADE_MAX_UNPACKED": str(MB)})
    assert line == "Error: " + limit_error(bomb, MB, "1 MiB") and not (tmp_path / "x.png").exists()
    assert error_line("render", bomb, env={"SHADE_MAX_UNPACKED": "lots"}) == \
        "Error: SHADE_MAX_UNPACKED='lots' must be a whole number of bytes"
    # raised by the user, the same archive loads: its mesh is the triangle, the zeros are no mesh
    ok = zip_bomb(tmp_path / "ok.zip", 2 * MB, name="zeros.bin")
    assert str(pytest.raises(ShadeError, shade.load_mesh, ok, max_unpacked=MB).value) == limit_error(ok, MB, "1 MiB")
    assert len(shade.load_mesh(ok, max_unpacked=4 * MB).faces) == 1


def test_formats_that_are_zip_files_are_bounded_too(tmp_path):
    bomb = zip_bomb(tmp_path / "bomb.3mf")  # 3MF (and ZAE, 3DXML) are zip files that trimesh unpacks whole
    error, peak = peak_bytes(lambda: shade.load_mesh(bomb, max_unpacked=MB))
    assert str(error) == limit_error(bomb, MB, "1 MiB").replace("the archive ", "") and peak < 8 * MB


def test_a_zip_whose_headers_lie(tmp_path):
    real = zip_bomb(tmp_path / "real.zip", 20 * MB).read_bytes()
    small, big = (struct.pack("<I", 100), struct.pack("<I", 0xFFFFFFF0))
    for size, path in ((small, tmp_path / "small.zip"), (big, tmp_path / "big.zip")):
        data = bytearray(real)
        local = data.index(b"bomb.obj") - 30  # the member's local header (its name comes at byte 30)
        central = data.rindex(b"bomb.obj") - 46  # its central-directory entry (the name at byte 46)
        assert data[local:local + 4] == b"PK\x03\x04" and data[central:central + 4] == b"PK\x01\x02"
        data[local + 22:local + 26] = size
        data[central + 24:central + 28] = size
        path.write_bytes(bytes(data))
    # says 100 bytes, holds 20 MB: reading stops at 100 and the checksum fails
    error, peak = peak_bytes(lambda: shade.load_mesh(tmp_path / "small.zip", max_unpacked=MB))
    assert str(error) == f"cannot read mesh {tmp_path}/small.zip: Bad CRC-32 for file 'bomb.obj'" and peak < 8 * MB
    # says 4 GiB: refused before anything is unpacked
    error, peak = peak_bytes(lambda: shade.load_mesh(tmp_path / "big.zip"))
    assert str(error) == limit_error(tmp_path / "big.zip", 1 << 30, "1 GiB") and peak < 8 * MB


def test_tar_and_bz2_bombs_stop_at_the_limit(tmp_path):
    for mode in ("gz", "bz2"):
        path = tmp_path / f"bomb.tar.{mode}"
        with tarfile.open(path, f"w:{mode}") as tar:
            info = tarfile.TarInfo("tri.obj")
            info.size = len(TRI)
            tar.addfile(info, io.BytesIO(TRI.encode()))
            info = tarfile.TarInfo("bomb.obj")
            info.size = 20 * MB if mode == "gz" else 4 * MB
            tar.addfile(info, Zeros())
        error, peak = peak_bytes(lambda: shade.load_mesh(path, max_unpacked=MB))
        assert str(error) == limit_error(path, MB, "1 MiB") and peak < 8 * MB
    path = tmp_path / "bomb.obj.bz2"
    with bz2.open(path, "wb") as f:
        f.write(TRI.encode())
        zeros(f, 4 * MB)
    error, peak = peak_bytes(lambda: shade.load_mesh(path, max_unpacked=MB))
    assert str(error) == limit_error(path, MB, "1 MiB") and peak < 8 * MB


def test_archives_under_the_limit_load_with_their_companions(tmp_path):
    mtl = "newmtl red\nKd 1 0 0\n"
    obj = "mtllib m.mtl\nusemtl red\n" + TRI
    with zipfile.ZipFile(tmp_path / "a.zip", "w") as z:
        z.writestr("m.obj", obj)
        z.writestr("m.mtl", mtl)
        z.writestr("README.txt", "not a mesh")
    with tarfile.open(tmp_path / "a.tar.gz", "w:gz") as tar:
        for name, text in (("m.obj", obj), ("m.mtl", mtl)):
            info = tarfile.TarInfo(name)
            info.size = len(text)
            tar.addfile(info, io.BytesIO(text.encode()))
    (tmp_path / "m.obj").write_text(obj)
    (tmp_path / "m.mtl").write_text(mtl)
    plain = shade.load_mesh(tmp_path / "m.obj")
    for name in ("a.zip", "a.tar.gz"):
        m = shade.load_mesh(tmp_path / name)
        assert m.vertices.tolist() == plain.vertices.tolist() and m.materials[0].kd == (1.0, 0.0, 0.0)
    with zipfile.ZipFile(tmp_path / "broken.zip", "w") as z:
        z.writestr("bad.ply", "ply\nformat ascii 1.0\nelement vertex 99999\nproperty float x\nend_header\n0\n")
    assert error_line("render", tmp_path / "broken.zip") == (
        f"Error: cannot read mesh {tmp_path}/broken.zip: bad.ply: an ASCII PLY whose header counts 99999 rows "
        "but whose 2 bytes of data hold at most 1 (truncated or corrupt)")


# ---- 11. headers that claim more than the file holds; NaN vertices -----------------------------------

PLY_HEAD = ("ply\nformat {fmt} 1.0\nelement vertex {n}\nproperty float x\nproperty float y\nproperty float z\n"
            "element face 1\nproperty list uchar int vertex_indices\nend_header\n")


def test_counts_past_the_file_size_are_refused_before_reading(tmp_path):
    n = 2 ** 40
    (tmp_path / "a.ply").write_text(PLY_HEAD.format(fmt="ascii", n=n) + "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    body = struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + struct.pack("<B3i", 3, 0, 1, 2)
    (tmp_path / "b.ply").write_bytes(PLY_HEAD.format(fmt="binary_little_endian", n=n).encode() + body)
    (tmp_path / "c.off").write_text(f"OFF\n{n} 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    t = tmp_path
    assert error_line("render", t / "a.ply") == (
        f"Error: cannot read mesh {t}/a.ply: an ASCII PLY whose header counts {n + 1} rows but whose 26 bytes "
        "of data hold at most 13 (truncated or corrupt)")
    assert error_line("render", t / "b.ply") == (
        f"Error: cannot read mesh {t}/b.ply: a binary PLY whose header counts {n + 1} rows (at least "
        f"{12 * n + 1} bytes) but the file has 49 bytes of data (truncated or corrupt)")
    assert error_line("render", t / "c.off") == (
        f"Error: cannot read mesh {t}/c.off: an OFF file whose header counts {n} vertices and 1 faces but whose "
        "29 bytes after it hold at most 15 lines (truncated or corrupt)")


def test_nan_vertices_are_numbered_as_the_file_numbers_them(tmp_path):
    # trimesh drops the unused first vertex and renumbers; the error names the v line an f line would use
    (tmp_path / "two.obj").write_text("o a\nv 5 5 5\nv 0 0 0\nv 1 0 0\nv 0 1 0\nf 2 3 4\n"
                                      "o b\nv 0 0 1\nv nan 0 1\nv 0 1 1\nf 5 6 7\n")
    (tmp_path / "unused.obj").write_text(TRI + "v 0 0 nan\n")
    (tmp_path / "n.ply").write_text(PLY_HEAD.format(fmt="ascii", n=3) + "0 0 0\nnan 0 0\ninf 1 0\n3 0 1 2\n")
    t = tmp_path
    for name, message in (("two.obj", "1 vertex has NaN or infinite coordinates (first: vertex 6)"),
                          ("unused.obj", "1 vertex has NaN or infinite coordinates (first: vertex 4)"),
                          ("n.ply", "2 vertices have NaN or infinite coordinates (first: vertex 2)")):
        assert error_line("render", t / name) == f"Error: {t}/{name}: {message}; repair the mesh before rendering"


def test_nan_vertices_under_a_transform_print_no_numpy_warning(tmp_path):
    m = trimesh.Trimesh([[0, 0, 0], [np.inf, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    scene = trimesh.Scene()
    scene.add_geometry(m, transform=trimesh.transformations.rotation_matrix(0.5, [0, 0, 1]))
    scene.export(tmp_path / "s.glb")
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        with pytest.raises(ShadeError) as info:
            shade.load_mesh(tmp_path / "s.glb")
    assert str(info.value) == (f"{tmp_path}/s.glb: 1 vertex has NaN or infinite coordinates (first: vertex 2); "
                               "repair the mesh before rendering")


# ---- 13. what trimesh misreads -------------------------------------------------------------------

def test_old_windows_nan_and_inf_spellings_are_refused_as_nan(tmp_path):
    (tmp_path / "w.obj").write_text("v 0 0 0\nv 1 0 0\nv 1.#IND 1 0\nv -1.#QNAN 0 0\nv 0 1.#INF00 0\n"
                                    "v 0 -1.#IND00 0\nf 1 2 3\nf 1 2 4\nf 1 2 5\nf 1 2 6\n")
    assert error_line("render", tmp_path / "w.obj") == (
        f"Error: {tmp_path}/w.obj: 4 vertices have NaN or infinite coordinates (first: vertex 3); "
        "repair the mesh before rendering")


def test_ply_headers_ending_in_a_bare_cr_are_read(tmp_path):
    sphere = trimesh.creation.icosphere(1)
    ascii_ply = sphere.export(file_type="ply", encoding="ascii")
    binary_ply = sphere.export(file_type="ply")
    for name, data in (("a", ascii_ply), ("b", binary_ply)):
        end = data.index(b"end_header\n") + 11
        assert b"\r" not in data[:end]
        (tmp_path / f"{name}.ply").write_bytes(data)
        (tmp_path / f"{name}_cr.ply").write_bytes(data[:end].replace(b"\n", b"\r") + data[end:])
        want, got = shade.load_mesh(tmp_path / f"{name}.ply"), shade.load_mesh(tmp_path / f"{name}_cr.ply")
        assert len(got.faces) == 80 and got.vertices.tobytes() == want.vertices.tobytes()
        assert got.faces.tobytes() == want.faces.tobytes()
    (tmp_path / "all_cr.ply").write_bytes(ascii_ply.replace(b"\n", b"\r"))  # the body too (text: any line end)
    assert shade.load_mesh(tmp_path / "all_cr.ply").faces.tobytes() == want.faces.tobytes()


STRIP_V = [(0, 0, 0), (1, 0, 0), (0, 1, 0), (1, 1, 0), (0, 2, 0), (1, 2, 0), (5, 5, 0), (6, 5, 0), (5, 6, 0)]
STRIPS = [0, 1, 2, 3, 4, 5, -1, 6, 7, 8, 8]  # a strip of four, then one triangle (and a repeated vertex)
STRIP_TRIS = [[0, 1, 2], [2, 1, 3], [2, 3, 4], [4, 3, 5], [6, 7, 8]]


def strip_ply(fmt):
    head = ("ply\nformat {} 1.0\nelement vertex 9\nproperty float x\nproperty float y\nproperty float z\n"
            "element tristrips 1\nproperty list int int vertex_indices\nend_header\n").format(fmt)
    if fmt == "ascii":
        return (head + "".join("%g %g %g\n" % v for v in STRIP_V) +
                " ".join(map(str, [len(STRIPS)] + STRIPS)) + "\n").encode()
    e = ">" if "big" in fmt else "<"
    return head.encode() + struct.pack(f"{e}27f", *np.ravel(STRIP_V)) + struct.pack(f"{e}{len(STRIPS) + 1}i",
                                                                                  len(STRIPS), *STRIPS)


def test_ply_triangle_strips_become_triangles_with_one_winding(tmp_path):
    for fmt in ("ascii", "binary_little_endian", "binary_big_endian"):
        (tmp_path / "s.ply").write_bytes(strip_ply(fmt))
        m = shade.load_mesh(tmp_path / "s.ply")
        assert m.vertices[m.faces].tolist() == np.asarray(STRIP_V, float)[STRIP_TRIS].tolist(), fmt
        assert m.face_normals.tolist() == [[0.0, 0.0, 1.0]] * 5  # every other one reversed: all face +z
    (tmp_path / "d.ply").write_bytes(strip_ply("ascii").replace(b"11 0 1 2 3 4 5 -1 6 7 8 8", b"3 0 1 1"))
    assert error_line("render", tmp_path / "d.ply") == (
        f"Error: {tmp_path}/d.ply has 1 tristrips row (vertex_indices), but no triangle could be read from them "
        "(unsupported or malformed); shade renders triangle meshes")


def test_faces_that_cannot_be_read_are_not_called_a_point_cloud(tmp_path):
    (tmp_path / "two.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2\nf 2 3\n")
    (tmp_path / "idx.ply").write_text(PLY_HEAD.format(fmt="ascii", n=3).replace("vertex_indices", "vertex_idx") +
                                      "0 0 0\n1 0 0\n0 1 0\n3 0 1 2\n")
    t = tmp_path
    assert error_line("render", t / "two.obj") == (
        f"Error: {t}/two.obj has 2 face lines, but no triangle could be read from them (unsupported or malformed); "
        "shade renders triangle meshes")
    assert error_line("render", t / "idx.ply") == (
        f"Error: cannot read mesh {t}/idx.ply: its PLY faces have no vertex_indices list (lists: vertex_idx); "
        "it is not supported")


def binary_off(vertices, faces, letters="", extra=0):
    """A Geomview binary OFF: counts, then each vertex (x y z and `extra` more floats), then each
    face as n, its indices, a colour count and the colours (faces given as (indices, rgb) have some)."""
    out = f"{letters}OFF BINARY\n".encode() + struct.pack(">3i", len(vertices), len(faces), 0)
    for v in vertices:
        out += struct.pack(f">{3 + extra}f", *v, *range(extra))
    for f in faces:
        idx, rgb = f if isinstance(f, tuple) else (f, ())
        out += struct.pack(f">{len(idx) + 2}i", len(idx), *idx, len(rgb)) + struct.pack(f">{len(rgb)}f", *rgb)
    return out


def test_binary_off_is_read(tmp_path):
    V = [(0, 0, 0), (1, 0, 0), (1, 1, 0), (0, 1, 0), (2, 0.5, 0)]
    text = "OFF\n5 2 0\n" + "".join("%g %g %g\n" % v for v in V) + "4 0 1 2 3\n3 1 4 2\n"
    (tmp_path / "t.off").write_text(text)
    want = shade.load_mesh(tmp_path / "t.off")
    cases = {"quad.off": binary_off(V, [[0, 1, 2, 3], ([1, 4, 2], (1.0, 0.0, 0.0))]),
             "normals.off": binary_off(V, [[0, 1, 2, 3], [1, 4, 2]], "CN", extra=7),
             "tris.off": binary_off(V, [[1, 4, 2], [0, 1, 2], [2, 3, 0]])}  # the fast path
    for name, data in cases.items():
        (tmp_path / name).write_bytes(data)
        m = shade.load_mesh(tmp_path / name)
        assert m.vertices.tolist() == want.vertices.tolist() and m.faces.tolist() == want.faces.tolist(), name
    (tmp_path / "cut.off").write_bytes(cases["tris.off"][:-8])
    assert error_line("render", tmp_path / "cut.off") == (
        f"Error: cannot read mesh {tmp_path}/cut.off: a binary OFF whose faces run past the end of the file "
        "(truncated or corrupt)")
    (tmp_path / "huge.off").write_bytes(b"OFF BINARY\n" + struct.pack(">3i", 2 ** 31 - 1, 1, 0))
    assert error_line("render", tmp_path / "huge.off") == (
        f"Error: cannot read mesh {tmp_path}/huge.off: a binary OFF whose header counts 2147483647 vertices and "
        f"1 faces (at least {4 * (3 + 3 * (2 ** 31 - 1) + 2)} bytes) but the file has 12 bytes after its first line "
        "(truncated or corrupt)")


# ---- review of issue 12: textures, archives, scenes, glTF and PLY headers ---------------------------

LIMIT_HINT = ("the limit for a mesh's data; raise it with the environment variable SHADE_MAX_UNPACKED=BYTES "
              "(max_unpacked= in Python)")


def png_header(w, h):
    """A PNG that says it is w x h (its pixel data is cut short): PIL knows its size unread."""
    import zlib

    def chunk(kind, data):
        return struct.pack(">I", len(data)) + kind + data + struct.pack(">I", zlib.crc32(kind + data))
    return (b"\x89PNG\r\n\x1a\n" + chunk(b"IHDR", struct.pack(">IIBBBBB", w, h, 8, 2, 0, 0, 0)) +
            chunk(b"IDAT", zlib.compress(bytes(100))) + chunk(b"IEND", b""))


def textured_obj(folder, png: bytes, name="t.png"):
    (folder / name).write_bytes(png)
    (folder / "t.mtl").write_text(f"newmtl m\nKd 1 1 1\nmap_Kd {name}\n")
    (folder / "t.obj").write_text("mtllib t.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0 0\nvt 1 0\nvt 0 1\nusemtl m\n"
                                  "f 1/1 2/2 3/3\n")
    return folder / "t.obj"


def test_a_texture_past_the_limit_is_left_out_with_a_note_before_it_is_decoded(tmp_path):
    # 20000 x 20000 texels would be 9.6 GB as float64: only its size is read; Pillow's bomb check prints nothing
    obj = textured_obj(tmp_path, png_header(20000, 20000))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m, peak = peak_bytes(lambda: shade.load_mesh(obj))
    assert m.materials[0].texture is None and m.uv is None and peak < 8 * MB and caught == []
    assert m.notes == (f"the texture t.png is 20000x20000 texels, 9600000000 bytes (8.94 GiB) to render, over "
                       f"1073741824 bytes (1 GiB), {LIMIT_HINT}",)
    # 9500 x 9500 is over Pillow's warning size (89 M pixels): no warning, the same note
    obj = textured_obj(tmp_path, png_header(9500, 9500))
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        m = shade.load_mesh(obj)
    assert caught == [] and m.materials[0].texture is None and "9500x9500 texels" in m.notes[0]
    # a real one: charged at 24 bytes a texel, so a small limit leaves it out; the CLI says so with -v
    from PIL import Image
    image = io.BytesIO()
    Image.new("RGB", (64, 64), (255, 0, 0)).save(image, "PNG")
    obj = textured_obj(tmp_path, image.getvalue())
    assert shade.load_mesh(obj).materials[0].texture.shape == (64, 64, 3)
    m = shade.load_mesh(obj, max_unpacked=50_000)
    assert m.materials[0].texture is None and m.notes == (
        f"the texture t.png is 64x64 texels, 98304 bytes (96 KiB) to render, over 50000 bytes (48.8 KiB), {LIMIT_HINT}",)
    r = CliRunner(env={"SHADE_MAX_UNPACKED": "50000"}).invoke(
        cli, ["render", str(obj), "-o", str(tmp_path / "x.png"), "--size", "32x24", "-v"])
    assert r.exit_code == 0 and (f"note: {obj}: the texture t.png is 64x64 texels, 98304 bytes (96 KiB) to render, "
                                 f"over 50000 bytes (48.8 KiB), {LIMIT_HINT} (rendered without it)") in r.stderr


def test_a_gltf_texture_past_the_limit_is_left_out_with_a_note(tmp_path):
    from PIL import Image
    mesh = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    mesh.visual = trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [0, 1]], image=Image.new("RGB", (64, 64)))
    mesh.export(tmp_path / "t.glb")
    assert shade.load_mesh(tmp_path / "t.glb").materials[0].texture is not None
    m = shade.load_mesh(tmp_path / "t.glb", max_unpacked=50_000)
    assert m.materials[0].texture is None and m.notes == (
        f"its PNG texture is 64x64 texels, 98304 bytes (96 KiB) to render, over 50000 bytes (48.8 KiB), {LIMIT_HINT}",)


def junk_zip(path, junk=20 * MB, mesh=TRI, extra=()):
    with zipfile.ZipFile(path, "w", zipfile.ZIP_DEFLATED) as z:
        z.writestr("tri.obj", mesh)
        for name, text in extra:
            z.writestr(name, text)
        with z.open("junk.bin", "w") as f:
            zeros(f, junk)
    return path


def test_archive_members_that_no_mesh_names_are_never_unpacked(tmp_path):
    path = junk_zip(tmp_path / "junk.zip", extra=[("m.mtl", "newmtl red\nKd 1 0 0\n")],
                    mesh="mtllib m.mtl\nusemtl red\n" + TRI)
    m, peak = peak_bytes(lambda: shade.load_mesh(path, max_unpacked=64 * MB))
    assert len(m.faces) == 1 and m.materials[0].kd == (1.0, 0.0, 0.0) and peak < 8 * MB
    tar = tmp_path / "junk.tar.gz"
    with tarfile.open(tar, "w:gz") as t:
        info = tarfile.TarInfo("tri.obj")
        info.size = len(TRI)
        t.addfile(info, io.BytesIO(TRI.encode()))
        info = tarfile.TarInfo("junk.bin")
        info.size = 20 * MB
        t.addfile(info, Zeros())
    m, peak = peak_bytes(lambda: shade.load_mesh(tar, max_unpacked=64 * MB))
    assert len(m.faces) == 1 and peak < 8 * MB  # walked past, not kept


def test_a_member_is_read_into_one_buffer(tmp_path):
    from shade.loaders import Budget
    path = junk_zip(tmp_path / "junk.zip")
    with zipfile.ZipFile(path) as z, z.open("junk.bin") as f:
        data, peak = peak_bytes(lambda: Budget(64 * MB).read(f, "x"))
    assert len(data) == 20 * MB and peak < 20 * MB * 1.4  # not the chunks and their join (2x)


def test_an_archive_of_too_many_meshes_is_refused_at_once(tmp_path):
    path = tmp_path / "many.zip"
    with zipfile.ZipFile(path, "w") as z:
        for k in range(1001):
            z.writestr(f"m{k}.obj", TRI)
    assert error_line("render", path) == (f"Error: {path} holds 1001 mesh files, over the 1000 an archive may hold; "
                                          "unpack it and render the meshes you need")


def test_a_scene_shares_one_budget_and_reads_hard_links_once(tmp_path, monkeypatch):
    big = TRI + "#" * (3 * MB) + "\n"  # a 3 MB mesh member (it compresses to a few kB)
    junk_zip(tmp_path / "a.zip", junk=0, mesh=big)
    junk_zip(tmp_path / "b.zip", junk=0, mesh=big)
    os.link(tmp_path / "a.zip", tmp_path / "a2.zip")
    (tmp_path / "s.toml").write_text('[[meshes]]\nfile = "a.zip"\n[[meshes]]\nfile = "a2.zip"\n')
    reads = []
    real = shade.loaders.read
    monkeypatch.setattr(shade.loaders, "read", lambda p, **k: reads.append(p) or real(p, **k))
    monkeypatch.setenv("SHADE_MAX_UNPACKED", str(5 * MB))
    assert len(shade.scene.load_scene(tmp_path / "s.toml").mesh().faces) == 2 and len(reads) == 1
    (tmp_path / "s.toml").write_text('[[meshes]]\nfile = "a.zip"\n[[meshes]]\nfile = "b.zip"\n')
    with pytest.raises(ShadeError) as e:  # each fits in 5 MB; both do not
        shade.scene.load_scene(tmp_path / "s.toml").mesh()
    assert str(e.value) == (f"the archive {tmp_path}/b.zip unpacks to more than {5 * MB} bytes (5 MiB), the limit for a "
                            "mesh's data; if you trust the file, raise it with the environment variable "
                            "SHADE_MAX_UNPACKED=BYTES (max_unpacked= in Python)")


def gltf(path, nodes=None, accessors=(), **changes):
    """A one-triangle glTF (POSITION, NORMAL, indices in a data: URI) with nodes, extra accessors and
    changes (key: function of the JSON) of its own."""
    import base64
    import json
    blob = (np.array([[0, 0, 0], [1, 0, 0], [0, 1, 0]], np.float32).tobytes() +
            np.array([[0, 0, 1]] * 3, np.float32).tobytes() + np.array([0, 1, 2], np.uint32).tobytes())
    g = {"asset": {"version": "2.0"}, "scene": 0, "scenes": [{"nodes": [0]}], "nodes": nodes or [{"mesh": 0}],
         "meshes": [{"primitives": [{"attributes": {"POSITION": 0, "NORMAL": 1}, "indices": 2}]}],
         "buffers": [{"byteLength": len(blob),
                      "uri": "data:application/octet-stream;base64," + base64.b64encode(blob).decode()}],
         "bufferViews": [{"buffer": 0, "byteOffset": 0, "byteLength": 36}, {"buffer": 0, "byteOffset": 36,
                          "byteLength": 36}, {"buffer": 0, "byteOffset": 72, "byteLength": 12}],
         "accessors": [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3", "min": [0, 0, 0],
                        "max": [1, 1, 0]}, {"bufferView": 1, "componentType": 5126, "count": 3, "type": "VEC3"},
                       {"bufferView": 2, "componentType": 5125, "count": 3, "type": "SCALAR"}] + list(accessors)}
    for change in changes.values():
        change(g)
    path.write_text(json.dumps(g))
    return path


def test_gltf_accessors_are_charged_before_trimesh_fills_them(tmp_path):
    path = gltf(tmp_path / "zeros.gltf", accessors=[{"componentType": 5126, "count": 300_000_000, "type": "VEC3"}])
    assert path.stat().st_size < 1000
    error, peak = peak_bytes(lambda: shade.load_mesh(path))
    assert str(error) == (f"{path}: its glTF accessors ask for more than 1073741824 bytes (1 GiB), the limit for a "
                          "mesh's data; if you trust the file, raise it with the environment variable "
                          "SHADE_MAX_UNPACKED=BYTES (max_unpacked= in Python)") and peak < 8 * MB
    sparse = {"componentType": 5126, "count": 3, "type": "VEC3", "sparse": {"count": 100_000_000}}
    assert "its glTF accessors ask for more than" in str(
        pytest.raises(ShadeError, shade.load_mesh, gltf(tmp_path / "sparse.gltf", accessors=[sparse])).value)
    # under the limit, zeros as the positions (40 M of them took 60 s and 7 GB) draw nothing: refused
    zeros = gltf(tmp_path / "z.gltf", accessors=[{"componentType": 5126, "count": 3_000_000, "type": "VEC3"}],
                 c=lambda g: g["meshes"][0]["primitives"][0]["attributes"].update(POSITION=3))
    assert error_line("render", zeros, "-o", tmp_path / "x.png") == (
        f"Error: cannot read mesh {zeros}: mesh 0's POSITION (accessor 3) has no bufferView, sparse values or extension "
        "to decode it: its 3000000 items are zeros, which draw nothing; the glTF is malformed or unsupported")
    # one view read many times over is charged for each copy past the first
    views = [{"bufferView": 0, "componentType": 5126, "count": 3, "type": "VEC3"}] * 100
    assert len(shade.load_mesh(gltf(tmp_path / "views.gltf", accessors=views)).faces) == 1
    assert "its glTF accessors ask for more than 2000 bytes" in str(pytest.raises(
        ShadeError, shade.load_mesh, tmp_path / "views.gltf", max_unpacked=2000).value)


def test_gltf_node_trees_that_trimesh_cannot_walk_are_one_error(tmp_path):
    cycle = gltf(tmp_path / "cycle.gltf", nodes=[{"mesh": 0, "children": [1]}, {"children": [0]}])
    assert error_line("render", cycle, "-o", tmp_path / "x.png") == (f"Error: cannot read mesh {cycle}: its nodes form a cycle (node 0 is its "
                                           "own ancestor); the glTF is malformed or unsupported")
    deep = gltf(tmp_path / "deep.gltf", nodes=[{"children": [k + 1]} for k in range(1001)] + [{"mesh": 0}])
    assert error_line("render", deep, "-o", tmp_path / "x.png") == (f"Error: cannot read mesh {deep}: its nodes are nested more than 1000 "
                                          "deep; the glTF is malformed or unsupported")
    many = gltf(tmp_path / "many.gltf", nodes=[{"mesh": 0}] + [{}] * 10_000)
    assert error_line("render", many, "-o", tmp_path / "x.png") == (f"Error: cannot read mesh {many}: it has 10001 nodes, over the 10000 shade "
                                          "reads; the glTF is malformed or unsupported")
    two = gltf(tmp_path / "two.gltf", nodes=[{"children": [1]}, {"mesh": 0}, {"children": [1]}],
               scenes=lambda g: g.update(scenes=[{"nodes": [0, 2]}]))
    assert error_line("render", two, "-o", tmp_path / "x.png") == (f"Error: cannot read mesh {two}: node 1 is a child of node 0 and of node 2 "
                                         "(glTF nodes form trees); the glTF is malformed or unsupported")


def test_a_node_scaled_to_zero_renders_flat(tmp_path):
    # a singular transform with stored normals: the part has zero area (drawn as nothing), no LinAlgError
    path = gltf(tmp_path / "flat.gltf", nodes=[{"children": [1, 2]}, {"mesh": 0, "scale": [0, 0, 0]},
                                               {"mesh": 0, "translation": [2, 0, 0]}])
    m = shade.load_mesh(path, normals="file")
    assert len(m.faces) == 2 and m.diagnostics["zero_area_faces"] == 1 and np.isfinite(m.vertex_normals).all()
    r = CliRunner().invoke(cli, ["render", str(path), "-o", str(tmp_path / "x.png"), "--size", "32x24"])
    assert r.exit_code == 0 and "Traceback" not in r.output


@pytest.mark.parametrize("change, reason", [
    (lambda g: g["bufferViews"][2].update(byteOffset=-4), "bufferView 2's byteOffset is -4, not a whole number of at least 0"),
    (lambda g: g["buffers"][0].update(uri="data:application/octet-stream;base64,@@@"),
     "buffer 0 has a data: URI that is not base64 data (data:...;base64,...)"),
    (lambda g: g["buffers"][0].update(uri="data:nonsense"), "buffer 0 has a data: URI that is not base64 data (data:...;base64,...)"),
    (lambda g: g["accessors"][0].update(componentType=1),
     "accessor 0 has componentType 1, which glTF does not have (5120, 5121, 5122, 5123, 5125, 5126)"),
    (lambda g: g["accessors"][0].update(type="MAT9"),
     "accessor 0 has type 'MAT9', which glTF does not have (SCALAR, VEC2, VEC3, VEC4, MAT2, MAT3, MAT4)"),
    (lambda g: g.update(scene=5), "its scene is 5, but the file has 1 scenes"),
    (lambda g: g["scenes"][0].update(nodes=[7]), "a node of scene 0 is 7, but the file has 1 nodes"),
    (lambda g: g["nodes"][0].update(mesh=3), "node 0's mesh is 3, but the file has 1 meshes"),
    (lambda g: g["meshes"][0]["primitives"][0].update(indices=9), "mesh 0's indices accessor is 9, but the file has 3 accessors"),
])
def test_malformed_gltf_says_what_is_wrong(tmp_path, change, reason):
    path = gltf(tmp_path / "bad.gltf", c=change)
    assert error_line("render", path) == f"Error: cannot read mesh {path}: {reason}; the glTF is malformed or unsupported"


PLY_BIN = ("ply\nformat binary_little_endian 1.0\n{extra}element vertex 3\nproperty float x\nproperty float y\n"
           "property float z\nelement face 1\nproperty list {count} int vertex_indices\nend_header\n")


@pytest.mark.parametrize("header, face, reason", [
    (PLY_BIN.replace("float z", "half z"), struct.pack("<B3i", 3, 0, 1, 2),
     "its PLY property vertex.z has type 'half', which shade does not read (char, int8, uchar, uint8, short, int16, "
     "ushort, uint16, int, int32, uint, uint32, int64, uint64, float16, float, float32, double, float64)"),
    (PLY_BIN.replace("{extra}", "element junk 0\n"), struct.pack("<B3i", 3, 0, 1, 2),  # was: 'prop_pop'
     "its PLY element 'junk' has no properties; it is not supported"),
    (PLY_BIN.replace("{extra}", "element junk 2\n"), struct.pack("<B3i", 3, 0, 1, 2),  # was: data type ''
     "its PLY element 'junk' has no properties; it is not supported"),
    (PLY_BIN.replace("{count}", "uint"), struct.pack("<I3i", 0xFFFFFFFF, 0, 1, 2),  # was: does not fit into a C int
     "a binary PLY whose first face row has a vertex_indices list of 4294967295 items, past the end of the file "
     "(truncated or corrupt)"),
    (PLY_BIN.replace("{count}", "int"), struct.pack("<i3i", -1, 0, 1, 2),
     "a binary PLY whose first face row has a vertex_indices list of -1 items, a negative length (truncated or corrupt)"),
    (PLY_BIN.replace("int vertex_indices", "vertex_indices"), struct.pack("<B3i", 3, 0, 1, 2),
     "its PLY header has an element or property line that cannot be read (missing words or a count that is not a "
     "number?)"),
])
def test_ply_that_trimesh_cannot_read_says_why(tmp_path, header, face, reason):
    path = tmp_path / "bad.ply"
    path.write_bytes(header.replace("{extra}", "").replace("{count}", "uchar").encode() +
                     struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0) + face)
    assert error_line("render", path) == f"Error: cannot read mesh {path}: {reason}"


def test_off_headers_in_any_case_are_read(tmp_path):
    for keyword in ("off", "Off", "coff"):
        body = "3 1 0\n0 0 0\n1 0 0\n0 1 0\n3 0 1 2" + (" 255 0 0 255" if keyword == "coff" else "") + "\n"
        if keyword == "coff":
            body = body.replace("0 0 0\n1 0 0\n0 1 0", "0 0 0 255 0 0 255\n1 0 0 255 0 0 255\n0 1 0 255 0 0 255")
        (tmp_path / "a.off").write_text(f"# made by hand\n{keyword}\n{body}")
        assert len(shade.load_mesh(tmp_path / "a.off").faces) == 1, keyword


def test_an_index_error_is_called_a_face_index_only_for_faces(tmp_path, monkeypatch):
    import shade.formats
    monkeypatch.setattr(shade.formats, "check_gltf", lambda *a: None)  # what trimesh says when nothing checks first
    path = gltf(tmp_path / "scene.gltf", c=lambda g: g.update(scene=5))
    line = error_line("render", path, "-o", tmp_path / "x.png")
    assert line.startswith(f"Error: cannot read mesh {path}: ") and "face" not in line


def test_a_binary_ply_with_no_face_rows_is_still_a_point_cloud(tmp_path):
    path = tmp_path / "points.ply"
    path.write_bytes(PLY_BIN.replace("{extra}", "").replace("{count}", "uchar").replace("face 1", "face 0").encode() +
                     struct.pack("<9f", 0, 0, 0, 1, 0, 0, 0, 1, 0))
    assert error_line("render", path) == (f"Error: {path} has no triangle faces (empty, truncated, or a point "
                                          "cloud?); shade renders triangle meshes")


def test_a_face_index_past_the_vertices_is_said_so_in_an_archive_too(tmp_path):
    (tmp_path / "f.obj").write_text("v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 9\n")
    with zipfile.ZipFile(tmp_path / "f.zip", "w") as z:
        z.write(tmp_path / "f.obj", "f.obj")
    reason = "a face refers to a vertex the file does not have (index 8 is out of bounds for axis 0 with size 3)"
    assert error_line("render", tmp_path / "f.obj") == f"Error: cannot read mesh {tmp_path}/f.obj: {reason}"
    assert error_line("render", tmp_path / "f.zip") == f"Error: cannot read mesh {tmp_path}/f.zip: f.obj in the archive: {reason}"


# ---- review 2: tar archives of many headers -------------------------------------------------------

def headers_tar(path, n, last=TRI):
    """A .tar.bz2 of n empty members (one header each, a few bytes once compressed), then a mesh."""
    empty = tarfile.TarInfo("a.txt")
    info = tarfile.TarInfo("tri.obj")
    info.size = len(last)
    with bz2.open(path, "wb") as f:
        f.write(empty.tobuf(format=tarfile.USTAR_FORMAT) * n + info.tobuf(format=tarfile.USTAR_FORMAT))
        f.write(last.encode().ljust(512, b"\0") + b"\0" * 1024)


def test_a_tar_of_too_many_headers_is_refused_and_its_headers_are_not_kept(tmp_path, monkeypatch):
    from shade import loaders

    monkeypatch.setattr(loaders, "MAX_ARCHIVE_MEMBERS", 1000)
    path = tmp_path / "many.tar.bz2"
    headers_tar(path, 1000)
    error, peak = peak_bytes(lambda: shade.load_mesh(path))
    assert str(error) == (f"{path} holds more than 1000 members, over what an archive may hold; unpack it and "
                          "render the meshes you need") and peak < 2 * MB
    monkeypatch.setattr(loaders, "MAX_ARCHIVE_MEMBERS", 100_000)
    headers_tar(path, 20_000)  # under the cap: read, without a list of every header on the way
    mesh, peak = peak_bytes(lambda: shade.load_mesh(path))
    assert mesh.vertices.tolist() == [[0, 0, 0], [1, 0, 0], [0, 1, 0]] and peak < 4 * MB, peak


# ---- review 2: vertices that are not x y z, textures that are not images, material values -----------

def test_vertices_that_are_not_x_y_z_are_one_error(tmp_path):
    (tmp_path / "two.obj").write_text("v 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n")
    assert error_line("render", tmp_path / "two.obj", "-o", tmp_path / "x.png") == (
        f"Error: {tmp_path}/two.obj has vertices of 2 coordinates, not 3 (x y z); shade renders 3-D triangle meshes")
    flat = trimesh.Trimesh(np.array([[0, 0], [1, 0], [0, 1]], float), [[0, 1, 2]], process=False)
    assert str(pytest.raises(ShadeError, shade.load_mesh, flat).value) == (
        "the mesh has vertices of 2 coordinates, not 3 (x y z); shade renders 3-D triangle meshes")
    for kind, count in (("VEC2", 2), ("VEC4", 4), ("SCALAR", 1)):
        view = {"buffer": 0, "byteOffset": 0, "byteLength": 4 * 3 * count}
        path = gltf(tmp_path / f"{kind}.gltf", accessors=[{"bufferView": 3, "componentType": 5126, "count": 3,
                                                           "type": kind}],
                    c=lambda g: (g["bufferViews"].append(view),
                                 g["meshes"][0]["primitives"][0]["attributes"].update(POSITION=3)))
        assert error_line("render", path, "-o", tmp_path / "x.png") == (
            f"Error: cannot read mesh {path}: mesh 0's POSITION (accessor 3) has type {kind}, not VEC3; the glTF is "
            "malformed or unsupported")
    path = gltf(tmp_path / "i.gltf", c=lambda g: g["accessors"][2].update(type="VEC3", count=1))
    assert error_line("render", path, "-o", tmp_path / "x.png") == (
        f"Error: cannot read mesh {path}: mesh 0's indices (accessor 2) has type VEC3, not SCALAR; the glTF is "
        "malformed or unsupported")


def test_gltf_texture_entries_that_are_not_textures_are_one_error(tmp_path):
    def material(texture):
        return lambda g: (g.update(materials=[{"pbrMetallicRoughness": {"baseColorTexture": texture}}]),
                          g["meshes"][0]["primitives"][0].update(material=0))
    for texture, shown in ((6, "6"), ("", '""'), ({"index": 0}, None)):
        path = gltf(tmp_path / "t.gltf", c=material(texture))
        line = error_line("render", path, "-o", tmp_path / "x.png")
        assert line == (f"Error: cannot read mesh {path}: material 0's baseColorTexture is {shown}, not an object "
                        "with an index; the glTF is malformed or unsupported" if shown else
                        f"Error: cannot read mesh {path}: material 0's baseColorTexture index is 0, but the file has "
                        "0 textures; the glTF is malformed or unsupported")
    path = gltf(tmp_path / "u.gltf", c=lambda g: g.update(images=[{"uri": True}]))
    assert error_line("render", path, "-o", tmp_path / "x.png") == (
        f"Error: cannot read mesh {path}: image 0's uri is true, not a string; the glTF is malformed or unsupported")


def test_a_texture_that_is_not_an_image_is_left_out(tmp_path):
    from shade.loaders import _surface

    m = trimesh.Trimesh([[0, 0, 0], [1, 0, 0], [0, 1, 0]], [[0, 1, 2]], process=False)
    m.visual = trimesh.visual.TextureVisuals(uv=[[0, 0], [1, 0], [0, 1]],
                                             material=trimesh.visual.material.PBRMaterial(baseColorTexture=6))
    assert _surface(m)[0].texture is None and _surface(m)[2] is None
    mesh = shade.load_mesh(m)
    assert mesh.uv is None and mesh.materials[0].texture is None


def mtl_obj(folder, mtl, vt="vt 0 0\nvt 1 0\nvt 0 1\n"):
    (folder / "t.png").write_bytes(T_PNG)
    (folder / "m.mtl").write_text("newmtl m\n" + mtl)
    (folder / "m.obj").write_text(f"mtllib m.mtl\nv 0 0 0\nv 1 0 0\nv 0 1 0\n{vt}usemtl m\nf 1/1 2/2 3/3\n")
    return folder / "m.obj"


def _png():
    from PIL import Image
    out = io.BytesIO()
    Image.new("RGB", (2, 2), (255, 0, 0)).save(out, "PNG")
    return out.getvalue()


T_PNG = _png()


def test_material_values_that_are_not_finite_numbers_are_left_out_with_a_note(tmp_path):
    obj = mtl_obj(tmp_path, "Kd nan nan nan\nKa 1e308 0 0\nKs -1 0 0\nNs inf\nd x\nillum x\n")
    with warnings.catch_warnings():
        warnings.simplefilter("error")  # trimesh's numpy RuntimeWarning (overflow) is not printed
        mesh = shade.load_mesh(obj)
    material = mesh.materials[0]
    assert (material.ka, material.kd, material.ks, material.ns, material.d) == (None, None, None, None, None)
    assert mesh.notes == (
        "material m: its Ka '1e+308 0.0 0.0' is not 3 finite numbers from 0 to 1000000",
        "material m: its Kd 'nan nan nan' is not 3 finite numbers from 0 to 1000000",
        "material m: its Ks '-1.0 0.0 0.0' is not 3 finite numbers from 0 to 1000000",
        "material m: its Ns 'inf' is not a finite number from 0 to 1000000",
        "material m: its d 'x' is not a finite number",
        "material m: its illum 'x' is not a finite number"), mesh.notes
    r = CliRunner().invoke(cli, ["render", str(obj), "-o", str(tmp_path / "x.png"), "--size", "8x6", "-v"])
    assert r.exit_code == 0 and "Traceback" not in r.output and "RuntimeWarning" not in r.output
    assert f"note: {obj}: material m: its Kd 'nan nan nan' is not 3 finite numbers from 0 to 1000000" in r.stderr
    # a value an MTL gives in letters (Ns x, Kd a b c) is no traceback either
    obj = mtl_obj(tmp_path, "Kd a b c\nNs x\n")
    r = CliRunner().invoke(cli, ["render", str(obj), "-o", str(tmp_path / "x.png"), "--size", "8x6"])
    assert r.exit_code == 0 and "Traceback" not in r.output and "rror" not in r.output


def test_texture_coordinates_of_one_number_drop_the_texture_with_a_note(tmp_path):
    obj = mtl_obj(tmp_path, "Kd 1 1 1\nmap_Kd t.png\n", vt="vt 0\nvt 1\nvt 0.5\n")
    mesh = shade.load_mesh(obj)
    assert mesh.uv is None and mesh.materials[0].texture is None and mesh.materials[0].kd == (1.0, 1.0, 1.0)
    note = "material m: its texture has no texture coordinates of 2 finite numbers for each vertex"
    assert mesh.notes == (note,)
    for mode in ("flat", "gouraud", "phong"):
        r = CliRunner().invoke(cli, ["render", str(obj), "-o", str(tmp_path / "x.png"), "--size", "8x6", "-v",
                                     "--mode", mode])
        assert r.exit_code == 0 and f"note: {obj}: {note} (rendered without it)" in r.stderr
    good = mtl_obj(tmp_path, "Kd 1 1 1\nmap_Kd t.png\n")
    textured = shade.load_mesh(good)
    assert textured.uv.shape == (3, 2) and textured.materials[0].texture is not None and textured.notes == ()
    bad = mtl_obj(tmp_path, "Kd 1 1 1\nmap_Kd t.png\n", vt="vt 0 nan\nvt 1 0\nvt 0 1\n")
    assert shade.load_mesh(bad).uv is None
