"""GLU quadrics under a point light with attenuation: a smooth sphere (gluQuadricNormals
GLU_SMOOTH, GL_SMOOTH), a faceted cylinder (GLU_FLAT normals, drawn under GL_FLAT: each quad
one colour, lit at its provoking vertex) on a floor disk (gluDisk), each placed with
glPushMatrix/glPopMatrix and given its own material (specular, shininess)."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

def init():
    global smooth, faceted
    glClearColor(0.05, 0.05, 0.1, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glShadeModel(GL_SMOOTH)
    glLightfv(GL_LIGHT0, GL_AMBIENT, (0.05, 0.05, 0.05, 1.0))
    glLightfv(GL_LIGHT0, GL_DIFFUSE, (1.0, 1.0, 1.0, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glLightf(GL_LIGHT0, GL_CONSTANT_ATTENUATION, 0.6)
    glLightf(GL_LIGHT0, GL_LINEAR_ATTENUATION, 0.05)
    glLightf(GL_LIGHT0, GL_QUADRATIC_ATTENUATION, 0.02)
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, (0.1, 0.1, 0.1, 1.0))
    smooth = gluNewQuadric()
    gluQuadricNormals(smooth, GLU_SMOOTH)
    faceted = gluNewQuadric()
    gluQuadricNormals(faceted, GLU_FLAT)

def material(diffuse, specular, shininess):
    glMaterialfv(GL_FRONT, GL_AMBIENT, [0.3 * c for c in diffuse[:3]] + [1.0])
    glMaterialfv(GL_FRONT, GL_DIFFUSE, diffuse)
    glMaterialfv(GL_FRONT, GL_SPECULAR, specular)
    glMaterialf(GL_FRONT, GL_SHININESS, shininess)

def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 2.5, 7.0, 0.0, 0.3, 0.0, 0.0, 1.0, 0.0)
    glLightfv(GL_LIGHT0, GL_POSITION, (-1.0, 3.0, 2.5, 1.0))  # a point light, in world space

    glPushMatrix()  # the sphere
    glTranslatef(-1.3, 0.9, 0.0)
    material((0.8, 0.1, 0.1, 1.0), (0.9, 0.9, 0.9, 1.0), 60.0)
    gluSphere(smooth, 0.9, 32, 24)
    glPopMatrix()

    glPushMatrix()  # the cylinder, its axis turned from z to y
    glTranslatef(1.3, 0.0, 0.0)
    glRotatef(-90.0, 1.0, 0.0, 0.0)
    material((0.2, 0.5, 0.9, 1.0), (0.5, 0.5, 0.5, 1.0), 20.0)
    glShadeModel(GL_FLAT)
    gluCylinder(faceted, 0.6, 0.4, 1.8, 12, 4)
    glTranslatef(0.0, 0.0, 1.8)
    gluDisk(faceted, 0.0, 0.4, 12, 1)  # its lid
    glShadeModel(GL_SMOOTH)
    glPopMatrix()

    glPushMatrix()  # the floor disk
    glRotatef(-90.0, 1.0, 0.0, 0.0)
    material((0.6, 0.6, 0.5, 1.0), (0.0, 0.0, 0.0, 1.0), 1.0)
    gluDisk(smooth, 0.0, 3.0, 48, 8)
    glPopMatrix()
    glutSwapBuffers()

def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(40.0, w / h, 1.0, 30.0)
    glMatrixMode(GL_MODELVIEW)

glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"quadrics")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
