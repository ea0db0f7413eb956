"""A lecture's OpenGL program, unmodified: shade run docs/lecture.py [--mode flat|gouraud|phong]"""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *


def init():
    glClearColor(0.08, 0.08, 0.12, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glLightfv(GL_LIGHT0, GL_POSITION, (2.0, 3.0, 4.0, 1.0))   # a point light, in eye space
    glMaterialfv(GL_FRONT, GL_AMBIENT_AND_DIFFUSE, (0.8, 0.35, 0.2, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 50.0)
    glEnable(GL_NORMALIZE)                                   # glScalef below stretches the normals
    glShadeModel(GL_SMOOTH)


def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glLoadIdentity()
    gluLookAt(0.0, 0.5, 3.2, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    glPushMatrix()
    glTranslatef(-0.8, 0.0, 0.0)
    gluSphere(gluNewQuadric(), 0.65, 12, 8)                 # a coarse GLU sphere
    glPopMatrix()
    glPushMatrix()
    glTranslatef(0.8, 0.0, 0.0)
    glScalef(1.0, 1.3, 1.0)
    glutSolidTorus(0.2, 0.45, 10, 16)                       # freeglut's torus
    glPopMatrix()
    glutSwapBuffers()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(35.0, w / h, 1.0, 10.0)
    glMatrixMode(GL_MODELVIEW)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(320, 200)
glutCreateWindow(b"flat, Gouraud, Phong")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
