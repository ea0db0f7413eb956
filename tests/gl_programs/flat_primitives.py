"""Every glBegin mode that fills, under GL_FLAT with a colour per vertex, unlit: which vertex
gives each primitive its colour (the provoking vertex) is the point. Top row: GL_TRIANGLES,
GL_TRIANGLE_STRIP, GL_TRIANGLE_FAN; bottom row: GL_QUADS, GL_QUAD_STRIP, GL_POLYGON."""
import math
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

PALETTE = [(1.0, 0.2, 0.2), (0.2, 1.0, 0.2), (0.3, 0.3, 1.0), (1.0, 1.0, 0.2),
           (1.0, 0.3, 1.0), (0.2, 1.0, 1.0), (1.0, 0.6, 0.1), (0.9, 0.9, 0.9)]


def vertex(i, x, y):
    glColor3f(*PALETTE[i % len(PALETTE)])
    glVertex2f(x, y)


def cell(col, row, mode, points):
    glPushMatrix()
    glTranslatef(-2.0 + 2.0 * col, 1.0 - 2.0 * row, 0.0)
    glBegin(mode)
    for i, (x, y) in enumerate(points):
        vertex(i, x, y)
    glEnd()
    glPopMatrix()


def display():
    glClear(GL_COLOR_BUFFER_BIT)
    glShadeModel(GL_FLAT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    cell(0, 0, GL_TRIANGLES, [(-0.8, -0.7), (0.0, -0.7), (-0.4, 0.7), (0.1, -0.7), (0.8, -0.7), (0.45, 0.7)])
    cell(1, 0, GL_TRIANGLE_STRIP, [(-0.8, -0.6), (-0.6, 0.6), (-0.2, -0.6), (0.0, 0.6), (0.4, -0.6), (0.7, 0.6)])
    fan = [(0.0, -0.7)] + [(0.8 * math.cos(math.radians(a)), -0.7 + 1.4 * math.sin(math.radians(a)))
                           for a in (10, 45, 80, 115, 150, 170)]
    cell(2, 0, GL_TRIANGLE_FAN, fan)
    cell(0, 1, GL_QUADS, [(-0.8, -0.7), (-0.1, -0.7), (-0.1, 0.0), (-0.8, 0.0),
                          (0.0, -0.2), (0.8, -0.2), (0.7, 0.7), (0.1, 0.6)])
    cell(1, 1, GL_QUAD_STRIP, [(-0.8, -0.6), (-0.8, 0.6), (-0.3, -0.5), (-0.3, 0.5),
                               (0.2, -0.6), (0.2, 0.6), (0.8, -0.4), (0.8, 0.4)])
    hexagon = [(0.75 * math.cos(math.radians(60 * k + 15)), 0.75 * math.sin(math.radians(60 * k + 15)))
               for k in range(6)]
    cell(2, 1, GL_POLYGON, hexagon)
    glFlush()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    glOrtho(-3.0, 3.0, -2.0, 2.0, -1.0, 1.0)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_SINGLE | GLUT_RGB)
glutInitWindowSize(256, 256)
glutCreateWindow(b"flat primitives")
glClearColor(0.0, 0.0, 0.0, 1.0)
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
