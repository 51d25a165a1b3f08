#pragma once
// The OpenGL 3.3 core functions the renderer calls, loaded through the context's own
// GetProcAddress (OSMesa's or GLFW's), so one renderer serves both without linking libGL.

#include <GL/glcorearb.h>

#include <string>

#include "engine/error.h"

namespace engine::gl {

#define SKULLCUT_GL_FUNCTIONS(X)                                         \
  X(PFNGLGETSTRINGPROC, GetString)                                       \
  X(PFNGLGETERRORPROC, GetError)                                         \
  X(PFNGLVIEWPORTPROC, Viewport)                                         \
  X(PFNGLCLEARCOLORPROC, ClearColor)                                     \
  X(PFNGLCLEARPROC, Clear)                                               \
  X(PFNGLENABLEPROC, Enable)                                             \
  X(PFNGLDISABLEPROC, Disable)                                           \
  X(PFNGLBLENDFUNCPROC, BlendFunc)                                       \
  X(PFNGLDEPTHMASKPROC, DepthMask)                                       \
  X(PFNGLDEPTHFUNCPROC, DepthFunc)                                       \
  X(PFNGLPOLYGONOFFSETPROC, PolygonOffset)                               \
  X(PFNGLPIXELSTOREIPROC, PixelStorei)                                   \
  X(PFNGLREADPIXELSPROC, ReadPixels)                                     \
  X(PFNGLFINISHPROC, Finish)                                             \
  X(PFNGLCREATESHADERPROC, CreateShader)                                 \
  X(PFNGLSHADERSOURCEPROC, ShaderSource)                                 \
  X(PFNGLCOMPILESHADERPROC, CompileShader)                               \
  X(PFNGLGETSHADERIVPROC, GetShaderiv)                                   \
  X(PFNGLGETSHADERINFOLOGPROC, GetShaderInfoLog)                         \
  X(PFNGLDELETESHADERPROC, DeleteShader)                                 \
  X(PFNGLCREATEPROGRAMPROC, CreateProgram)                               \
  X(PFNGLATTACHSHADERPROC, AttachShader)                                 \
  X(PFNGLBINDATTRIBLOCATIONPROC, BindAttribLocation)                     \
  X(PFNGLLINKPROGRAMPROC, LinkProgram)                                   \
  X(PFNGLGETPROGRAMIVPROC, GetProgramiv)                                 \
  X(PFNGLGETPROGRAMINFOLOGPROC, GetProgramInfoLog)                       \
  X(PFNGLDELETEPROGRAMPROC, DeleteProgram)                               \
  X(PFNGLUSEPROGRAMPROC, UseProgram)                                     \
  X(PFNGLGETUNIFORMLOCATIONPROC, GetUniformLocation)                     \
  X(PFNGLUNIFORMMATRIX4FVPROC, UniformMatrix4fv)                         \
  X(PFNGLUNIFORMMATRIX3FVPROC, UniformMatrix3fv)                         \
  X(PFNGLUNIFORM3FVPROC, Uniform3fv)                                     \
  X(PFNGLUNIFORM1FPROC, Uniform1f)                                       \
  X(PFNGLGENVERTEXARRAYSPROC, GenVertexArrays)                           \
  X(PFNGLBINDVERTEXARRAYPROC, BindVertexArray)                           \
  X(PFNGLDELETEVERTEXARRAYSPROC, DeleteVertexArrays)                     \
  X(PFNGLGENBUFFERSPROC, GenBuffers)                                     \
  X(PFNGLBINDBUFFERPROC, BindBuffer)                                     \
  X(PFNGLBUFFERDATAPROC, BufferData)                                     \
  X(PFNGLDELETEBUFFERSPROC, DeleteBuffers)                               \
  X(PFNGLVERTEXATTRIBPOINTERPROC, VertexAttribPointer)                   \
  X(PFNGLENABLEVERTEXATTRIBARRAYPROC, EnableVertexAttribArray)           \
  X(PFNGLDRAWARRAYSPROC, DrawArrays)                                     \
  X(PFNGLDRAWELEMENTSPROC, DrawElements)

struct Functions {
#define SKULLCUT_GL_DECLARE(type, name) type name = nullptr;
  SKULLCUT_GL_FUNCTIONS(SKULLCUT_GL_DECLARE)
#undef SKULLCUT_GL_DECLARE

  // Throws GeometryError naming the first function the context does not have.
  template <class Loader>
  void load(Loader getProc) {
#define SKULLCUT_GL_LOAD(type, name)                                                     \
  name = reinterpret_cast<type>(getProc("gl" #name));                                    \
  if (!name) throw engine::GeometryError("OpenGL context lacks gl" #name " (needs 3.3 core)");
    SKULLCUT_GL_FUNCTIONS(SKULLCUT_GL_LOAD)
#undef SKULLCUT_GL_LOAD
  }
};

}  // namespace engine::gl
