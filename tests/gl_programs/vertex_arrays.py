"""Vertex arrays from numpy: a torus built as float32 position and normal arrays and drawn
with glVertexPointer/glNormalPointer/glDrawElements (uint32 triangle indices), and a flat
ground of two triangles drawn with glDrawArrays. Smooth shading, one white point light."""
import sys

import numpy as np
from OpenGL.GL import *
from OpenGL.GLU import *
from OpenGL.GLUT import *

def torus(R=1.0, r=0.4, n_major=48, n_minor=24):
    u = np.linspace(0.0, 2.0 * np.pi, n_major, endpoint=False)
    v = np.linspace(0.0, 2.0 * np.pi, n_minor, endpoint=False)
    uu, vv = np.meshgrid(u, v, indexing="ij")
    centre = np.stack([R * np.cos(uu), R * np.sin(uu), np.zeros_like(uu)], axis=-1)
    normal = np.stack([np.cos(vv) * np.cos(uu), np.cos(vv) * np.sin(uu), np.sin(vv)], axis=-1)
    positions = (centre + r * normal).reshape(-1, 3).astype(np.float32)
    normals = normal.reshape(-1, 3).astype(np.float32)
    i, j = np.meshgrid(np.arange(n_major), np.arange(n_minor), indexing="ij")
    a = i * n_minor + j
    b = ((i + 1) % n_major) * n_minor + j
    c = ((i + 1) % n_major) * n_minor + (j + 1) % n_minor
    d = i * n_minor + (j + 1) % n_minor
    faces = np.stack([a, b, c, a, c, d], axis=-1).reshape(-1, 3).astype(np.uint32)
    return positions, normals, faces

POSITIONS, NORMALS, FACES = torus()
GROUND = np.array([[-3, -1.2, -3], [-3, -1.2, 3], [3, -1.2, 3],
                   [-3, -1.2, -3], [3, -1.2, 3], [3, -1.2, -3]], dtype=np.float32)
GROUND_N = np.tile(np.array([0.0, 1.0, 0.0], dtype=np.float32), (6, 1))

def init():
    glClearColor(0.3, 0.35, 0.45, 1.0)
    glEnable(GL_DEPTH_TEST)
    glEnable(GL_LIGHTING)
    glEnable(GL_LIGHT0)
    glShadeModel(GL_SMOOTH)
    glLightfv(GL_LIGHT0, GL_POSITION, (2.0, 4.0, 3.0, 1.0))
    glLightfv(GL_LIGHT0, GL_SPECULAR, (1.0, 1.0, 1.0, 1.0))
    glEnableClientState(GL_VERTEX_ARRAY)
    glEnableClientState(GL_NORMAL_ARRAY)

def display():
    glClear(GL_COLOR_BUFFER_BIT | GL_DEPTH_BUFFER_BIT)
    glMatrixMode(GL_MODELVIEW)
    glLoadIdentity()
    gluLookAt(0.0, 2.0, 5.0, 0.0, -0.2, 0.0, 0.0, 1.0, 0.0)

    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.5, 0.5, 0.45, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.0, 0.0, 0.0, 1.0))
    glVertexPointer(3, GL_FLOAT, 0, GROUND)
    glNormalPointer(GL_FLOAT, 0, GROUND_N)
    glDrawArrays(GL_TRIANGLES, 0, 6)

    glPushMatrix()
    glRotatef(-60.0, 1.0, 0.0, 0.0)
    glRotatef(15.0, 0.0, 1.0, 0.0)
    glMaterialfv(GL_FRONT, GL_DIFFUSE, (0.9, 0.5, 0.1, 1.0))
    glMaterialfv(GL_FRONT, GL_SPECULAR, (0.7, 0.7, 0.7, 1.0))
    glMaterialf(GL_FRONT, GL_SHININESS, 50.0)
    glVertexPointer(3, GL_FLOAT, 0, POSITIONS)
    glNormalPointer(GL_FLOAT, 0, NORMALS)
    glDrawElements(GL_TRIANGLES, FACES.size, GL_UNSIGNED_INT, FACES)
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
glutCreateWindow(b"vertex arrays")
init()
glutDisplayFunc(display)
glutReshapeFunc(reshape)
glutMainLoop()
