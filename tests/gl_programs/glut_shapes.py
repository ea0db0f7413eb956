"""GLUT's own solids, as a course's first lit scene draws them: glutSolidTeapot in the middle,
glutSolidSphere, glutSolidCube, glutSolidTorus and glutSolidCone around it, each with its own
material, one white light, smooth shading."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *


def material(r, g, b):
    glMaterialfv(GL_FRONT, GL_AMBIENT, (0.2 * r, 0.2 * g, 0.2 * b, 1.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (r, g, b, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.6, 0.6, 0.6, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 40.0)


def init():
    glClearColor(0.12, 0.12, 0.15, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glEnable(GL_NORMALIZE)
    glShadeModel(GL_SMOOTH)
    glLightfv(GL_LIGHT0, GL_POSITION, (3.0, 5.0, 5.0, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))


def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 2.0, 7.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    material(0.8, 0.7, 0.3)
    glutSolidTeapot(0.8)
    for (x, y), draw in (((-2.0, 1.2), lambda: glutSolidSphere(0.6, 24, 16)),
                         ((2.0, 1.2), lambda: glutSolidCube(0.9)),
                         ((-2.0, -1.2), lambda: glutSolidTorus(0.2, 0.5, 16, 32)),
                         ((2.0, -1.2), lambda: glutSolidCone(0.5, 1.0, 24, 4))):
        glPushMatrix()
        glTranslatef(x, y, 0.0)
        glRotatef(-60.0, 1.0, 0.0, 0.0)
        material(0.3 + 0.3 * (x > 0), 0.5, 0.9 - 0.4 * (y < 0))
        draw()
        glPopMatrix()
    glutSwapBuffers()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(45.0, w / h, 1.0, 30.0)
    glMatrixMode(GL_MODELVIEW)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"GLUT shapes")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
