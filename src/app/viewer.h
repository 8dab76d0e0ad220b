// The desktop viewer, `vvis view [FILE]` (vvis manual chapters 3-5): a GLFW window with
// Dear ImGui menus over the same registry, classification and view objects as the command
// line. viewer_app.h holds the state; viewer.cpp the window, input and menus;
// viewer_tf_editor.cpp the transfer-function editor; viewer_script.cpp the scripted mode
// the tests and the README screenshots drive it with.
#pragma once

#include <CLI/CLI.hpp>

namespace vvis::app {

void add_view_command(CLI::App& app);

}  // namespace vvis::app
