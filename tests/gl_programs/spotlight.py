"""A spot light (cutoff 25 degrees, exponent 15) shining down at a slant on a finely
tessellated floor (80 x 80 quads, so per-vertex lighting resolves the cone's edge), compiled
once into a display list (glGenLists/glNewList/glCallList), with a small sphere in the beam.
A dim ambient shows the rest of the floor. Local viewer on, for the floor's highlight."""
import sys

from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

N = 80
floor_list = 0
ball = None

def build_floor():
    global floor_list
    floor_list = glGenLists(1)
    glNewList(floor_list, GL_COMPILE)
    glNormal3f(0.0, 1.0, 0.0)
    step = 8.0 / N
    for i in range(N):
        x0 = -4.0 + i * step
        glBegin(GL_QUAD_STRIP)
        for j in range(N + 1):
            z = -4.0 + j * step
            glVertex3f(x0, 0.0, z)
            glVertex3f(x0 + step, 0.0, z)
        glEnd()
    glEndList()

def init():
    global ball
    glClearColor(0.0, 0.0, 0.0, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glShadeModel(GL_SMOOTH)
    glLightModelfv(GL_LIGHT_MODEL_AMBIENT, (0.08, 0.08, 0.08, 1.0))
    glLightModeli(GL_LIGHT_MODEL_LOCAL_VIEWER, GL_TRUE)
    glLightfv(GL_LIGHT0, GL_DIFFUSE, (1.0, 0.95, 0.8, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glLightf(GL_LIGHT0, GL_SPOT_CUTOFF, 25.0)
    glLightf(GL_LIGHT0, GL_SPOT_EXPONENT, 15.0)
    glMaterialfv(GL_FRONT, GL_AMBIENT, (0.5, 0.5, 0.6, 1.0))
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.7, 0.7, 0.8, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.3, 0.3, 0.3, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 40.0)
    build_floor()
    ball = gluNewQuadric()

def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 4.0, 7.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0)
    glLightfv(GL_LIGHT0, GL_POSITION, (-2.0, 4.0, 1.0, 1.0))
    glLightfv(GL_LIGHT0, GL_SPOT_DIRECTION, (0.45, -1.0, -0.35))
    glCallList(floor_list)
    glPushMatrix()
    glTranslatef(0.2, 0.5, -0.6)
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.9, 0.3, 0.2, 1.0))
    gluSphere(ball, 0.5, 24, 16)
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.7, 0.7, 0.8, 1.0))
    glPopMatrix()
    glutSwapBuffers()

def reshape(w, h):
    glViewport(0, 0, w, h)
    glMatrixMode(GL_PROJECTION)
    glLoadIdentity()
    gluPerspective(45.0, w / h, 0.5, 30.0)
    glMatrixMode(GL_MODELVIEW)

glutInit(sys.argv)
glutInitDisplayMode(GLUT_DOUBLE | GLUT_RGB | GLUT_DEPTH)
glutInitWindowSize(256, 256)
glutCreateWindow(b"spot light")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
