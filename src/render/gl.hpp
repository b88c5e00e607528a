// The OpenGL headers as used inside granflow_render. libOSMesa exports every GL entry point of
// the core profile directly, so the prototypes are used as is (no loader). Internal header.
#pragma once
#define GL_GLEXT_PROTOTYPES 1
#include <GL/gl.h>
#include <GL/glext.h>
#include <GL/osmesa.h>
