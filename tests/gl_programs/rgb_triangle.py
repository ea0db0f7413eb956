"""The first program of every course: an RGB triangle, colours interpolated (GL_SMOOTH), beside
the same triangle under GL_FLAT (one colour: its last vertex's, blue). No lighting."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *


def init():
    glClearColor(0.15, 0.15, 0.2, 1.0)


def triangle():
    glBegin(GL_TRIANGLES)
    glColor3f(1.0, 0.0, 0.0)
    glVertex2f(-0.8, -0.6)
    glColor3f(0.0, 1.0, 0.0)
    glVertex2f(0.8, -0.6)
    glColor3f(0.0, 0.0, 1.0)
    glVertex2f(0.0, 0.8)
    glEnd()


def display():
    glClear(GL_COLOR_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()

    glPushMatrix()
    glTranslatef(-1.0, 0.0, 0.0)
    glShadeModel(GL_SMOOTH)
    triangle()
    glPopMatrix()

    glPushMatrix()
    glTranslatef(1.0, 0.0, 0.0)
    glShadeModel(GL_FLAT)
    triangle()
    glPopMatrix()

    glFlush()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    aspect = w / h if h else 1.0
    gluOrtho2D(-2.0 * aspect, 2.0 * aspect, -2.0, 2.0)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_SINGLE | GLUT_RGB)
glutInitWindowSize(256, 256)
glutCreateWindow(b"RGB triangle")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
