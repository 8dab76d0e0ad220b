// vvis tf show|validate|suggest: print or check a transfer-function file, and suggest
// isovalues from the Laplacian-weighted histogram (docs/transfer-function.md).
#include <cstdio>
#include <string>
#include <variant>

#include "app/commands.h"
#include "classify/suggest.h"
#include "classify/tf_xml.h"

namespace vvis::app {

namespace {

void print_rgb(const char* label, const Rgb& c) {
    std::printf("    %-12s %g %g %g\n", label, double(c.r), double(c.g), double(c.b));
}

void print_tf(const TransferFunction& tf) {
    std::printf("%zu item(s), first enabled match wins\n", tf.items.size());
    for (size_t i = 0; i < tf.items.size(); ++i) {
        const TfItem& it = tf.items[i];
        const char* kind = std::holds_alternative<BoxItem>(it.shape)     ? "box"
                           : std::holds_alternative<CurveItem>(it.shape) ? "curve"
                                                                         : "triangle";
        std::printf("%zu. %s '%s'%s\n", i + 1, kind, it.description.c_str(),
                    it.enabled ? "" : " (disabled)");
        if (const auto* b = std::get_if<BoxItem>(&it.shape)) {
            std::printf("    density      %g .. %g\n    gradient     %g .. %g\n", b->density.min,
                        b->density.max, b->gradient.min, b->gradient.max);
            print_rgb("emissive", b->emissive);
            print_rgb("diffuse", b->diffuse);
            print_rgb("specular", b->specular);
            std::printf("    glossiness   %g\n    absorptivity %g\n", b->glossiness,
                        b->absorptivity);
        } else if (const auto* c = std::get_if<CurveItem>(&it.shape)) {
            for (const CurvePoint& p : c->points)
                std::printf("    point        density %g colour %g %g %g opacity %g\n", p.density,
                            double(p.color.r), double(p.color.g), double(p.color.b), p.opacity);
            std::printf("    shading      ambient %g diffuse %g specular %g exponent %g\n",
                        c->shading.ambient, c->shading.diffuse, c->shading.specular,
                        c->shading.exponent);
        } else {
            const auto& t = std::get<TriangleItem>(it.shape);
            std::printf(
                "    apex         density %g, half-width %g at gradient %g, gradient "
                "from %g, %s\n",
                t.density, t.half_width, t.gradient_max, t.gradient_min,
                t.ramp ? "linear ramp" : "constant");
            print_rgb("colour", t.color);
            std::printf("    opacity      %g\n", t.opacity);
            std::printf("    shading      ambient %g diffuse %g specular %g exponent %g\n",
                        t.shading.ambient, t.shading.diffuse, t.shading.specular,
                        t.shading.exponent);
        }
    }
}

}  // namespace

void add_tf_command(CLI::App& app) {
    auto* tf = app.add_subcommand("tf", "transfer functions: show, validate, suggest");
    tf->require_subcommand(1);

    auto show_path = std::make_shared<std::string>();
    auto* show = tf->add_subcommand("show", "print a transfer function");
    show->add_option("TF", *show_path, "transfer-function XML file")->required();
    show->callback([show_path]() { print_tf(load_transfer_function(*show_path)); });

    auto validate_path = std::make_shared<std::string>();
    auto* validate = tf->add_subcommand("validate", "check a transfer function; exit 2 if bad");
    validate->add_option("TF", *validate_path, "transfer-function XML file")->required();
    validate->callback([validate_path]() {
        const TransferFunction t = load_transfer_function(*validate_path);
        std::printf("%s: valid, %zu item(s)\n", validate_path->c_str(), t.items.size());
    });

    auto files = std::make_shared<std::vector<std::string>>();
    auto input = std::make_shared<InputOptions>();
    auto count = std::make_shared<int>(4);
    auto bins = std::make_shared<int>(256);
    auto write_tf = std::make_shared<std::string>();
    auto* suggest = tf->add_subcommand(
        "suggest",
        "isovalues of the strongest boundaries (Laplacian-weighted histogram), in "
        "data units, best first");
    suggest->add_option("FILE", *files, "volume file")->required();
    suggest->add_option("--count", *count, "how many (default 4)")->check(CLI::Range(1, 64));
    suggest->add_option("--bins", *bins, "histogram bins (default 256)")
        ->check(CLI::Range(8, 65536));
    suggest->add_option("--write-tf", *write_tf, "write a TF with one item per suggestion");
    add_input_options(*suggest, *input);
    suggest->callback([=]() {
        const Volume v = read_volume(*files, to_read_options(*input));
        std::vector<std::string> inputs = v.files;
        inputs.insert(inputs.end(), files->begin(), files->end());
        check_outputs(inputs, {{*write_tf, "--write-tf"}});
        const std::vector<IsovalueSuggestion> s = suggest_isovalues(v, *count, *bins);
        std::printf("rank  isovalue (data units)  stored value  density  score\n");
        for (size_t i = 0; i < s.size(); ++i)
            std::printf("%4zu  %21.6g  %12.6g  %7.4f  %5.3f\n", i + 1, s[i].data, s[i].stored,
                        s[i].density, s[i].score);
        if (s.empty()) std::printf("(none: the volume has no boundaries)\n");
        if (!write_tf->empty()) {
            save_transfer_function(transfer_function_from_suggestions(s), *write_tf);
            std::printf("wrote %s\n", write_tf->c_str());
        }
    });
}

}  // namespace vvis::app
