// GL plumbing shared by the GL renderers: an offscreen framebuffer read back into an Image,
// the vvis camera as fixed-function matrices, 2D textures, and drawing an Image (a CPU
// renderer's result, or a screenshot) as a textured quad. Needs a current context.
#pragma once

#include <memory>
#include <string>

#include "core/image.h"
#include "cpu/camera.h"
#include "gl/gl.h"

namespace vvis::gl {

// A framebuffer object with one colour attachment. The default RGBA32F keeps hundreds of
// blended slices free of 8-bit round-off; read() returns premultiplied float RGBA, row 0 at
// the top (GL's row 0 is the bottom).
class Framebuffer {
  public:
    Framebuffer(int width, int height, GLenum internal_format = GL_RGBA32F);
    ~Framebuffer();
    Framebuffer(const Framebuffer&) = delete;
    Framebuffer& operator=(const Framebuffer&) = delete;
    void bind() const;  // as the draw and read target, viewport = its size
    Image read() const;
    GLuint texture() const { return texture_; }
    int width() const { return width_; }
    int height() const { return height_; }

  private:
    int width_, height_;
    GLuint fbo_ = 0, texture_ = 0;
};

// A GL texture name owned by the object; default-constructed empty (name 0, no GL call),
// create() makes one in the current context.
class Texture {
  public:
    Texture() = default;
    static Texture create();
    ~Texture();
    Texture(Texture&& o) noexcept : name_(o.name_) { o.name_ = 0; }
    Texture& operator=(Texture&& o) noexcept;
    Texture(const Texture&) = delete;
    GLuint name() const { return name_; }

  private:
    GLuint name_ = 0;
};

// Loads GL_PROJECTION and GL_MODELVIEW so that world points land on the pixels the CPU
// renderers' rays go through (DESIGN section 3, View). Depth covers the box.
void load_camera_matrices(const Camera& camera, const double box_max[3]);
// The eye position of a perspective camera (the orbit centre for orthographic).
Vec3 eye_position(const Camera& camera);

// Uploads the image premultiplied into a texture with nearest filtering: RGBA8 (quantised
// to 8 bits per channel, lossless for 8-bit content; what a display shows) or, with
// exact = true, RGBA32F (bit for bit: what `vvis render --backend` writes).
Texture upload_image(const Image& image, bool exact = false);
// Uploads width x height float texels into texture `name` with linear filtering and
// clamped edges (slices, pre-integration tables).
void upload_float_texture(GLuint name, int width, int height, GLenum internal_format, GLenum format,
                          const float* data);
// Draws a texture over the whole viewport, premultiplied over what is there.
void draw_fullscreen(GLuint texture, double weight = 1.0);

// Compiles a GLSL fragment shader (fixed-function vertex stage) into a program; throws
// std::runtime_error with the compiler log.
GLuint compile_fragment_program(const char* source, const std::string& name);

}  // namespace vvis::gl
