"""Lights placed under a rotated modelview, and a matrix stack drawing several objects. A red
point light is positioned at (2.5, 0.5, 0) after glRotatef(210, 0, 1, 0), so it sits front left
at (-2.17, 0.5, 1.25) in world space; a dim blue directional light comes from above. A ring of
six cubes of GL_QUADS (normals per face, culled back faces) round a centre sphere, each placed
with glPushMatrix/glPopMatrix."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

def cube(size):
    s = size / 2.0
    glBegin(GL_QUADS)
    for axis in range(3):
        for sign in (1.0, -1.0):
            n = [0.0, 0.0, 0.0]
            n[axis] = sign
            glNormal3f(*n)
            u, v = (axis + 1) % 3, (axis + 2) % 3
            corners = [(-1, -1), (1, -1), (1, 1), (-1, 1)] if sign > 0 else [(-1, -1), (-1, 1), (1, 1), (1, -1)]
            for a, b in corners:
                p = [0.0, 0.0, 0.0]
                p[axis], p[u], p[v] = sign * s, a * s, b * s
                glVertex3f(*p)
    glEnd()

def init():
    global sphere
    glClearColor(0.0, 0.0, 0.0, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_CULL_FACE)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glEnable(GL_LIGHT1)
    glShadeModel(GL_SMOOTH)
    glLightfv(GL_LIGHT0, GL_DIFFUSE, (1.0, 0.3, 0.2, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 0.6, 0.5, 1.0))
    glLightf(GL_LIGHT0, GL_LINEAR_ATTENUATION, 0.15)
    glLightfv(GL_LIGHT1, GL_DIFFUSE, (0.2, 0.3, 0.6, 1.0))
    glLightfv(GL_LIGHT1, GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.9, 0.9, 0.9, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.8, 0.8, 0.8, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 30.0)
    sphere = gluNewQuadric()

def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 3.5, 6.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)

    glPushMatrix()
    glRotatef(210.0, 0.0, 1.0, 0.0)
    glLightfv(GL_LIGHT0, GL_POSITION, (2.5, 0.5, 0.0, 1.0))
    glPopMatrix()
    glLightfv(GL_LIGHT1, GL_POSITION, (0.0, 1.0, 0.2, 0.0))

    gluSphere(sphere, 0.8, 32, 24)
    for k in range(6):
        glPushMatrix()
        glRotatef(60.0 * k, 0.0, 1.0, 0.0)
        glTranslatef(2.2, 0.0, 0.0)
        glRotatef(20.0 * k, 1.0, 1.0, 0.0)
        cube(0.7)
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
glutCreateWindow(b"orbiting lights")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
