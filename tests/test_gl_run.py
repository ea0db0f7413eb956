"""`shade run`: an unmodified PyOpenGL + GLUT program, its frame written, its errors reported."""
import os
import subprocess
import sys
import textwrap

import imageio.v3 as iio
import numpy as np
import pytest

SHADE = [sys.executable, "-c", "import sys; from shade_cli.main import main; sys.argv[0] = 'shade'; main()"]

LECTURE = textwrap.dedent('''
    import sys
    from OpenGL.GL import *
    from OpenGL.GLU import *
    from OpenGL.GLUT import *

    def display():
        glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
        glLoadIdentity()
        gluLookAt(0, 0, 4, 0, 0, 0, 0, 1, 0)
        gluSphere(gluNewQuadric(), 1.0, 16, 8)
        glutSwapBuffers()

    def reshape(w, h):
        glViewport(0, 0, w, h)
        glMatrixMode(GL_PROJECTION)
        glLoadIdentity()
        gluPerspective(40.0, w / h, 1.0, 10.0)
        glMatrixMode(GL_MODELVIEW)

    glutInit(sys.argv)
    glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
    glutInitWindowSize(64, 48)
    glutCreateWindow(b"sphere")
    grey = float(sys.argv[1]) if len(sys.argv) > 1 else 0.0
    glClearColor(grey, grey, grey, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glMaterialfv(GL_FRONT, GL_SPECULAR, (1, 1, 1, 1))
    glMaterialf(GL_FRONT, GL_SHININESS, 30)
    glShadeModel(GL_SMOOTH)
    glutDisplayFunc(display)
    glutReshapeFunc(reshape)
    glutKeyboardFunc(lambda *a: sys.exit(3))   # never called
    glutMainLoop()
''')


def shade(tmp_path, *args):
    return subprocess.run([*SHADE, *map(str, args)], capture_output=True, text=True, timeout=600, cwd=tmp_path)


@pytest.fixture
def lecture(tmp_path):
    path = tmp_path / "lecture.py"
    path.write_text(LECTURE)
    return path


def test_run_writes_the_frame_beside_as_program_stem_png(tmp_path, lecture):
    p = shade(tmp_path, "run", "lecture.py")
    assert p.returncode == 0, p.stderr
    assert p.stdout.strip() == "lecture.png"
    image = iio.imread(tmp_path / "lecture.png")
    assert image.shape == (48, 64, 3)
    assert image[24, 32].max() > 100 and image[0, 0].tolist() == [0, 0, 0]  # a lit sphere on black


def test_run_size_mode_output_and_the_programs_own_arguments(tmp_path, lecture):
    p = shade(tmp_path, "run", "lecture.py", "0.5", "--size", "40x30", "--mode", "flat", "-o", "flat.png")
    assert p.returncode == 0, p.stderr
    flat = iio.imread(tmp_path / "flat.png")
    assert flat.shape == (30, 40, 3) and flat[0, 0].tolist() == [128, 128, 128]  # sys.argv[1] = 0.5
    p = shade(tmp_path, "run", "lecture.py", "0.5", "--size", "40x30", "-o", "smooth.png")
    assert p.returncode == 0, p.stderr
    smooth = iio.imread(tmp_path / "smooth.png")
    assert not np.array_equal(flat, smooth)
    p = shade(tmp_path, "run", "lecture.py", "--size", "40x30", "-o", "args.png", "--", "0.5", "--mode")
    assert p.returncode == 0, p.stderr  # after --, everything is the program's (sys.argv[2] = '--mode')
    assert np.array_equal(iio.imread(tmp_path / "args.png"), smooth)


def test_a_gl_function_outside_the_subset_is_one_line_with_the_programs_line(tmp_path):
    (tmp_path / "tex.py").write_text(textwrap.dedent('''
        from OpenGL.GL import *
        from OpenGL.GLUT import *
        glutInit()
        glutCreateWindow(b"t")
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGB, 1, 1, 0, GL_RGB, GL_UNSIGNED_BYTE, b"abc")
        glutMainLoop()
    '''))
    p = shade(tmp_path, "run", "tex.py")
    assert p.returncode == 1
    assert p.stderr.strip() == "Error: tex.py:6: shade.gl does not implement glTexImage2D"
    assert not (tmp_path / "tex.png").exists()


def test_a_program_that_raises_gets_its_own_traceback_and_no_picture(tmp_path):
    (tmp_path / "bad.py").write_text(textwrap.dedent('''
        from OpenGL.GL import *
        from OpenGL.GLUT import *

        def display():
            glClear(GL_COLOR_BUFFER_BIT)
            raise ValueError("the student's bug")

        glutInit()
        glutCreateWindow(b"t")
        glutDisplayFunc(display)
        glutMainLoop()
    '''))
    p = shade(tmp_path, "run", "bad.py")
    assert p.returncode == 1
    assert p.stderr.startswith("Traceback") and "ValueError: the student's bug" in p.stderr
    assert 'bad.py", line 7, in display' in p.stderr and "runpy" not in p.stderr
    assert not (tmp_path / "bad.png").exists()


def test_run_refuses_a_missing_program_and_a_non_png_output(tmp_path, lecture):
    p = shade(tmp_path, "run", "nothing.py")
    assert p.returncode == 1 and p.stderr.strip() == "Error: no such program: nothing.py"
    p = shade(tmp_path, "run", "lecture.py", "-o", "frame.jpg")
    assert p.returncode == 1 and "give a path ending in .png" in p.stderr
    assert not (tmp_path / "frame.jpg").exists()


def test_run_help_teaches_with_an_example(tmp_path):
    p = shade(tmp_path, "run", "--help")
    assert p.returncode == 0
    for words in ("glutMainLoop", "GL_PHONG_WIN", "--mode", "shade run lecture.py --mode phong"):
        assert words in p.stdout


def test_a_script_can_draw_into_a_context_and_save_it(tmp_path):
    """shade.gl without GLUT: a headless Context, current once made, saved as PNG."""
    code = textwrap.dedent('''
        import shade.gl as gl
        ctx = gl.Context(8, 6)
        gl.glBegin(gl.GL_TRIANGLES)
        gl.glColor3f(1, 0, 0)
        for x, y in ((-1, -1), (3, -1), (-1, 3)):
            gl.glVertex2f(x, y)
        gl.glEnd()
        print(ctx.save("red.png"))
    ''')
    p = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=300, cwd=tmp_path)
    assert p.returncode == 0, p.stderr
    image = iio.imread(os.path.join(tmp_path, "red.png"))
    assert image.shape == (6, 8, 3) and (image == [255, 0, 0]).all()
