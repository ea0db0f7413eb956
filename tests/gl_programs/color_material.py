"""GL_COLOR_MATERIAL: glColor3f per vertex sets the ambient and diffuse of a lit surface, a
height field z = f(x, y) drawn as GL_TRIANGLE_STRIP rows with a computed normal per vertex,
coloured by height (blue low, red high), with a white specular highlight from the material
(glMaterial shininess and specular) seen by a local viewer."""
import math
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

N = 40

def height(x, y):
    return 0.6 * math.exp(-(x * x + y * y) * 1.2) - 0.25 * math.exp(-((x - 1.0) ** 2 + (y + 0.8) ** 2) * 3.0)

def normal(x, y, e=1e-3):
    dx = (height(x + e, y) - height(x - e, y)) / (2 * e)
    dy = (height(x, y + e) - height(x, y - e)) / (2 * e)
    n = (-dx, -dy, 1.0)
    length = math.sqrt(n[0] ** 2 + n[1] ** 2 + 1.0)
    return n[0] / length, n[1] / length, n[2] / length

def colour(z):
    t = max(0.0, min(1.0, (z + 0.25) / 0.85))
    return t, 0.3 + 0.4 * (1.0 - abs(2.0 * t - 1.0)), 1.0 - t

def point(x, y):
    z = height(x, y)
    glColor3f(*colour(z))
    glNormal3f(*normal(x, y))
    glVertex3f(x, y, z)

def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, -4.0, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 1.0)
    glLightfv(GL_LIGHT0, GL_POSITION, (-3.0, -1.0, 2.5, 1.0))
    glRotatef(25.0, 0.0, 0.0, 1.0)
    step = 4.0 / N
    for i in range(N):
        x = -2.0 + i * step
        glBegin(GL_TRIANGLE_STRIP)
        for j in range(N + 1):
            y = -2.0 + j * step
            point(x, y)
            point(x + step, y)
        glEnd()
    glutSwapBuffers()

def init():
    glClearColor(0.2, 0.2, 0.2, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glShadeModel(GL_SMOOTH)
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE)
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.5, 0.5, 0.5, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 60.0)
    glColorMaterial(GL_FRONT, GL_AMBIENT_AND_DIFFUSE)
    glEnable(GL_COLOR_MATERIAL)

def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(40.0, w / h, 0.5, 20.0)
    glMatrixMode(GL_MODELVIEW)

glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"colour material")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
