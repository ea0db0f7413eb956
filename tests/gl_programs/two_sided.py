"""Two-sided lighting (GL_LIGHT_MODEL_TWO_SIDE) on an open cylinder tilted towards the viewer:
the outside is lit with the front material (gold), the inside, seen through the open top, with
the back material (blue), its normals flipped by GL. No culling."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

tube = None


def init():
    global tube
    glClearColor(0.9, 0.9, 0.9, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glShadeModel(GL_SMOOTH)
    glLightModeli(GL_LIGHT_MODEL_TWO_SIDE, GL_TRUE)
    glLightfv(GL_LIGHT0, GL_POSITION, (0.0, 2.0, 4.0, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glMaterialfv(GL_FRONT, GL_AMBIENT, (0.25, 0.2, 0.07, 1.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.75, 0.6, 0.22, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.63, 0.56, 0.37, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 51.0)
    glMaterialfv(GL_BACK, GL_AMBIENT, (0.05, 0.05, 0.2, 1.0))
    glMaterialfv(GL_BACK, GL_DIFFUSE, (0.2, 0.3, 0.9, 1.0))
    glMaterialfv(GL_BACK, GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    glMaterialf(GL_BACK, GL_SHININESS, 1.0)
    tube = gluNewQuadric()
    gluQuadricNormals(tube, GLU_SMOOTH)


def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 0.0, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    glRotatef(-55.0, 1.0, 0.0, 0.0)  # the open top towards the viewer
    glRotatef(20.0, 0.0, 1.0, 0.0)
    glTranslatef(0.0, 0.0, -1.0)
    gluCylinder(tube, 1.0, 1.0, 2.0, 40, 8)
    glFlush()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(45.0, w / h, 1.0, 20.0)
    glMatrixMode(GL_MODELVIEW)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_SINGLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"two-sided lighting")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
