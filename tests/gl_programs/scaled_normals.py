"""What a scaled modelview does to normals. Left: a sphere under glScalef(1, 3, 1) with
GL_NORMALIZE off (the inverse-transpose stretches the normals and the lighting goes wrong).
Middle: the same with GL_NORMALIZE. Right: a sphere under a uniform glScalef(0.5, 0.5, 0.5)
with GL_RESCALE_NORMAL (and no GL_NORMALIZE), lit as if unscaled."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

quad = None


def init():
    global quad
    glClearColor(0.0, 0.0, 0.0, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glLightfv(GL_LIGHT0, GL_POSITION, (1.0, 1.0, 1.0, 0.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.2, 0.8, 0.3, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.6, 0.6, 0.6, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 30.0)
    quad = gluNewQuadric()
    gluQuadricNormals(quad, GLU_SMOOTH)


def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    glTranslatef(0.0, 0.0, -12.0)

    glDisable(GL_NORMALIZE)
    glPushMatrix()
    glTranslatef(-2.6, 0.0, 0.0)
    glScalef(1.0, 3.0, 1.0)
    gluSphere(quad, 1.0, 32, 32)
    glPopMatrix()

    glEnable(GL_NORMALIZE)
    glPushMatrix()
    glScalef(1.0, 3.0, 1.0)
    gluSphere(quad, 1.0, 32, 32)
    glPopMatrix()
    glDisable(GL_NORMALIZE)

    glEnable(GL_RESCALE_NORMAL)
    glPushMatrix()
    glTranslatef(2.6, 0.0, 0.0)
    glScalef(0.5, 0.5, 0.5)
    gluSphere(quad, 2.0, 32, 32)
    glPopMatrix()
    glDisable(GL_RESCALE_NORMAL)
    glFlush()


def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(45.0, w / h, 1.0, 50.0)
    glMatrixMode(GL_MODELVIEW)


glutInit(sys.argv)
glutInitDisplayMode(GLUT_SINGLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"scaled normals")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
