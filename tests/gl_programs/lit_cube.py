"""A cube of GL_QUADS with one normal per face (glNormal3f before each face), lit by a white
directional light, rotated to show three faces. Its faces are wound clockwise seen from
outside, so the program says glFrontFace(GL_CW) and culls GL_BACK: a renderer that ignores
glFrontFace shows the cube's inside (or nothing)."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

# (normal, four corners clockwise seen from outside)
FACES = [
    ((0, 0, 1), [(-1, -1, 1), (-1, 1, 1), (1, 1, 1), (1, -1, 1)]),
    ((0, 0, -1), [(-1, -1, -1), (1, -1, -1), (1, 1, -1), (-1, 1, -1)]),
    ((1, 0, 0), [(1, -1, -1), (1, -1, 1), (1, 1, 1), (1, 1, -1)]),
    ((-1, 0, 0), [(-1, -1, -1), (-1, 1, -1), (-1, 1, 1), (-1, -1, 1)]),
    ((0, 1, 0), [(-1, 1, -1), (1, 1, -1), (1, 1, 1), (-1, 1, 1)]),
    ((0, -1, 0), [(-1, -1, -1), (-1, -1, 1), (1, -1, 1), (1, -1, -1)]),
]


def init():
    glClearColor(0.1, 0.1, 0.1, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glLightfv(GL_LIGHT0, GL_POSITION, (0.3, 0.8, 1.0, 0.0))  # directional (w = 0)
    glLightfv(GL_LIGHT0, GL_DIFFUSE, (1.0, 1.0, 1.0, 1.0))
    glLightfv(GL_LIGHT0, GL_AMBIENT, (0.1, 0.1, 0.1, 1.0))
    glMaterialfv(GL_FRONT, GL_AMBIENT, (0.3, 0.2, 0.1, 1.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.9, 0.6, 0.2, 1.0))
    glShadeModel(GL_FLAT)
    glFrontFace(GL_CW)
    glCullFace(GL_BACK)
    glEnable(GL_CULL_FACE)


def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    glRotatef(30.0, 1.0, 0.0, 0.0)
    glRotatef(-40.0, 0.0, 1.0, 0.0)
    glBegin(GL_QUADS)
    for normal, corners in FACES:
        glNormal3f(*normal)
        for c in corners:
            glVertex3f(*c)
    glEnd()
    glutSwapBuffers()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(45.0, w / h, 1.0, 20.0)
    glMatrixMode(GL_MODELVIEW)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"lit cube")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
