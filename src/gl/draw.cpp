#include "gl/draw.h"

#include <algorithm>
#include <cmath>
#include <cstring>
#include <stdexcept>
#include <vector>

namespace vvis::gl {

Framebuffer::Framebuffer(int width, int height, GLenum internal_format)
    : width_(width), height_(height) {
    glGenTextures(1, &texture_);
    glBindTexture(GL_TEXTURE_2D, texture_);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal_format), width, height, 0, GL_RGBA, GL_FLOAT,
                 nullptr);
    glGenFramebuffers(1, &fbo_);
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glFramebufferTexture2D(GL_FRAMEBUFFER, GL_COLOR_ATTACHMENT0, GL_TEXTURE_2D, texture_, 0);
    const GLenum status = glCheckFramebufferStatus(GL_FRAMEBUFFER);
    glBindTexture(GL_TEXTURE_2D, 0);
    if (status != GL_FRAMEBUFFER_COMPLETE) {
        glBindFramebuffer(GL_FRAMEBUFFER, 0);
        glDeleteFramebuffers(1, &fbo_);
        glDeleteTextures(1, &texture_);
        char buf[96];
        std::snprintf(buf, sizeof buf, "framebuffer %dx%d incomplete (status 0x%04x)", width,
                      height, unsigned(status));
        throw std::runtime_error(buf);
    }
    check_gl("Framebuffer");
}

Framebuffer::~Framebuffer() {
    glBindFramebuffer(GL_FRAMEBUFFER, 0);
    glDeleteFramebuffers(1, &fbo_);
    glDeleteTextures(1, &texture_);
}

void Framebuffer::bind() const {
    glBindFramebuffer(GL_FRAMEBUFFER, fbo_);
    glViewport(0, 0, width_, height_);
}

Image Framebuffer::read() const {
    bind();
    Image image(width_, height_);
    std::vector<float> rows(size_t(4) * size_t(width_) * size_t(height_));
    glPixelStorei(GL_PACK_ALIGNMENT, 1);
    glReadPixels(0, 0, width_, height_, GL_RGBA, GL_FLOAT, rows.data());
    check_gl("glReadPixels");
    const size_t row = size_t(4) * size_t(width_);
    for (int y = 0; y < height_; ++y)
        std::memcpy(image.pixel(0, y), rows.data() + size_t(height_ - 1 - y) * row,
                    row * sizeof(float));
    return image;
}

Texture Texture::create() {
    Texture t;
    glGenTextures(1, &t.name_);
    return t;
}

Texture::~Texture() {
    if (name_) glDeleteTextures(1, &name_);
}

Texture& Texture::operator=(Texture&& o) noexcept {
    if (this != &o) {
        if (name_) glDeleteTextures(1, &name_);
        name_ = o.name_;
        o.name_ = 0;
    }
    return *this;
}

Vec3 eye_position(const Camera& c) {
    return c.perspective ? c.centre - c.forward * c.eye_distance : c.centre;
}

void load_camera_matrices(const Camera& c, const double box_max[3]) {
    const double radius = 0.5 * std::sqrt(box_max[0] * box_max[0] + box_max[1] * box_max[1] +
                                          box_max[2] * box_max[2]) +
                          1e-6;
    const double half_w = 0.5 * c.width * c.pixel_size, half_h = 0.5 * c.height * c.pixel_size;
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    const Vec3 eye = eye_position(c);
    if (!c.perspective) {
        // Eye space z = -(p - centre).forward: the box lies within +-radius of 0.
        glOrtho(-half_w, half_w, -half_h, half_h, -radius * 1.01, radius * 1.01);
    } else {
        // The ray through (u, v) on the plane through the centre at eye_distance.
        const double d = c.eye_distance;
        const double far = d + radius * 1.01;
        const double near = std::max(1e-4 * radius, d - radius * 1.01);
        const double k = near / d;
        glFrustum(-half_w * k, half_w * k, -half_h * k, half_h * k, near, far);
    }
    // Rows: right, up, -forward; then translate by -eye.
    const double m[16] = {c.right.x,
                          c.up.x,
                          -c.forward.x,
                          0,
                          c.right.y,
                          c.up.y,
                          -c.forward.y,
                          0,
                          c.right.z,
                          c.up.z,
                          -c.forward.z,
                          0,
                          0,
                          0,
                          0,
                          1};
    glMatrixMode(GL_MODELVIEW);
    glLoadMatrixd(m);
    glTranslated(-eye.x, -eye.y, -eye.z);
}

Texture upload_image(const Image& image, bool exact) {
    // GL's row 0 is the bottom.
    std::vector<uint8_t> bytes;
    std::vector<float> floats;
    if (exact)
        floats.resize(size_t(4) * image.pixel_count());
    else
        bytes.resize(size_t(4) * image.pixel_count());
    const size_t row = size_t(4) * size_t(image.width);
    for (int y = 0; y < image.height; ++y) {
        const float* src = image.pixel(0, image.height - 1 - y);
        if (exact) {
            std::memcpy(floats.data() + size_t(y) * row, src, row * sizeof(float));
        } else {
            uint8_t* dst = bytes.data() + size_t(y) * row;
            for (size_t i = 0; i < row; ++i) dst[i] = uint8_t(quantize(src[i], 255));
        }
    }
    Texture t = Texture::create();
    glBindTexture(GL_TEXTURE_2D, t.name());
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_NEAREST);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    if (exact)
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA32F, image.width, image.height, 0, GL_RGBA, GL_FLOAT,
                     floats.data());
    else
        glTexImage2D(GL_TEXTURE_2D, 0, GL_RGBA8, image.width, image.height, 0, GL_RGBA,
                     GL_UNSIGNED_BYTE, bytes.data());
    glBindTexture(GL_TEXTURE_2D, 0);
    check_gl("upload_image");
    return t;
}

void upload_float_texture(GLuint name, int width, int height, GLenum internal_format, GLenum format,
                          const float* data) {
    glBindTexture(GL_TEXTURE_2D, name);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MIN_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_MAG_FILTER, GL_LINEAR);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_S, GL_CLAMP_TO_EDGE);
    glTexParameteri(GL_TEXTURE_2D, GL_TEXTURE_WRAP_T, GL_CLAMP_TO_EDGE);
    glPixelStorei(GL_UNPACK_ALIGNMENT, 1);
    glTexImage2D(GL_TEXTURE_2D, 0, GLint(internal_format), width, height, 0, format, GL_FLOAT,
                 data);
    glBindTexture(GL_TEXTURE_2D, 0);
}

void draw_fullscreen(GLuint texture, double weight) {
    glMatrixMode(GL_PROJECTION);
    glLoadIdentity();
    glMatrixMode(GL_MODELVIEW);
    glLoadIdentity();
    glEnable(GL_TEXTURE_2D);
    glBindTexture(GL_TEXTURE_2D, texture);
    glTexEnvi(GL_TEXTURE_ENV, GL_TEXTURE_ENV_MODE, GL_REPLACE);
    glEnable(GL_BLEND);
    if (weight == 1.0) {
        glBlendFunc(GL_ONE, GL_ONE_MINUS_SRC_ALPHA);
    } else {
        // A weighted sum of images (two-stack blending): dst += weight * src.
        glBlendColor(0, 0, 0, float(weight));
        glBlendFunc(GL_CONSTANT_ALPHA, GL_ONE);
    }
    glBegin(GL_QUADS);
    glTexCoord2d(0, 0);
    glVertex2d(-1, -1);
    glTexCoord2d(1, 0);
    glVertex2d(1, -1);
    glTexCoord2d(1, 1);
    glVertex2d(1, 1);
    glTexCoord2d(0, 1);
    glVertex2d(-1, 1);
    glEnd();
    glDisable(GL_BLEND);
    glBindTexture(GL_TEXTURE_2D, 0);
    glDisable(GL_TEXTURE_2D);
    check_gl("draw_fullscreen");
}

GLuint compile_fragment_program(const char* source, const std::string& name) {
    const GLuint shader = glCreateShader(GL_FRAGMENT_SHADER);
    glShaderSource(shader, 1, &source, nullptr);
    glCompileShader(shader);
    GLint ok = 0;
    glGetShaderiv(shader, GL_COMPILE_STATUS, &ok);
    char log[4096] = {0};
    if (!ok) {
        glGetShaderInfoLog(shader, sizeof log, nullptr, log);
        glDeleteShader(shader);
        throw std::runtime_error("shader " + name + " does not compile: " + log);
    }
    const GLuint program = glCreateProgram();
    glAttachShader(program, shader);
    glLinkProgram(program);
    glDeleteShader(shader);
    glGetProgramiv(program, GL_LINK_STATUS, &ok);
    if (!ok) {
        glGetProgramInfoLog(program, sizeof log, nullptr, log);
        glDeleteProgram(program);
        throw std::runtime_error("shader " + name + " does not link: " + log);
    }
    return program;
}

}  // namespace vvis::gl
