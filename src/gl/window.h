// A GLFW window with a GL compatibility context (the viewer's, and the GLFW tests').
// GLFW needs an X display: without one, create() throws NoDisplay.
#pragma once

#include <memory>
#include <stdexcept>
#include <string>

#include "gl/context.h"

struct GLFWwindow;

namespace vvis::gl {

struct NoDisplay : std::runtime_error {
    using std::runtime_error::runtime_error;
};

class Window : public Context {
  public:
    static std::unique_ptr<Window> create(int width, int height, const std::string& title,
                                          bool visible = true);
    ~Window() override;
    GLFWwindow* handle() const { return window_; }
    void* proc_address(const char* name) const override;
    void framebuffer_size(int* width, int* height) const;
    void swap_buffers();

  protected:
    void bind() override;

  private:
    explicit Window(GLFWwindow* w);
    GLFWwindow* window_;
};

}  // namespace vvis::gl
