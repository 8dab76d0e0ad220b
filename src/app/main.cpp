// vvis: the command line. Exit status 0 on success, 2 for bad arguments or bad input (with a
// message naming the file and the field), 1 for internal failure (DESIGN.md section 8).
#include <cstdio>
#include <exception>
#include <string>

#include "app/commands.h"
#include "core/error.h"
#include "cpu/registry.h"
#ifdef VVIS_HAVE_GL
#include "gl/texture.h"
#endif
#ifdef VVIS_HAVE_VIEWER
#include "app/viewer.h"
#endif

int main(int argc, char** argv) {
    CLI::App app{"vvis: volume rendering of 3D scalar fields", "vvis"};
    app.require_subcommand(1);
    app.set_version_flag("--version", "vvis 0.1");
    vvis::app::add_info_command(app);
    vvis::app::add_convert_command(app);
    vvis::app::add_generate_command(app);
    vvis::app::add_histogram_command(app);
    vvis::app::add_tf_command(app);
    vvis::register_cpu_renderers();
#ifdef VVIS_HAVE_GL
    vvis::gl::register_gl_renderers();
#endif
    vvis::app::add_render_command(app);
    vvis::app::add_compare_command(app);
    vvis::app::add_bench_command(app);
#ifdef VVIS_HAVE_GL
    vvis::app::add_budget_command(app);
#endif
#ifdef VVIS_HAVE_VIEWER
    vvis::app::add_view_command(app);
#endif
    // A first word that is no option and no command: named, with the commands (CLI11 would
    // only say that a subcommand is required).
    if (argc > 1 && argv[1][0] != '-') {
        bool known = false;
        std::string names;
        for (const CLI::App* sub : app.get_subcommands({})) {
            known = known || sub->get_name() == argv[1];
            names += (names.empty() ? "" : ", ") + sub->get_name();
        }
        if (!known) {
            std::fprintf(stderr, "vvis: unknown command '%s'; the commands: %s (vvis --help)\n",
                         argv[1], names.c_str());
            return 2;
        }
    }
    try {
        app.parse(argc, argv);
    } catch (const CLI::CallForHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForAllHelp& e) {
        return app.exit(e);
    } catch (const CLI::CallForVersion& e) {
        return app.exit(e);
    } catch (const CLI::ParseError& e) {
        app.exit(e);
        return 2;
    } catch (const vvis::InputError& e) {
        std::fprintf(stderr, "vvis: %s\n", e.what());
        return 2;
    } catch (const std::bad_alloc&) {
        std::fprintf(stderr, "vvis: out of memory\n");
        return 1;
    } catch (const std::exception& e) {
        std::fprintf(stderr, "vvis: internal error: %s\n", e.what());
        return 1;
    }
    return 0;
}
