#include "classify/tf_xml.h"

#include <pugixml.hpp>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <set>

#include "core/error.h"
#include "core/io/io_util.h"

namespace vvis {

namespace {

// Everything the parser needs to report "FILE: line N, <element>: message".
struct Context {
    const std::string& file;
    const std::string& text;

    int line_of(const pugi::xml_node& node) const {
        const ptrdiff_t off = node.offset_debug();
        if (off < 0) return 0;
        return 1 + int(std::count(text.begin(),
                                  text.begin() + std::min<ptrdiff_t>(off, text.size()), '\n'));
    }
    [[noreturn]] void fail(const pugi::xml_node& node, const std::string& msg) const {
        throw InputError(file, "line " + std::to_string(line_of(node)) + ", <" + node.name() + ">",
                         msg);
    }
};

void check_attributes(const Context& ctx, const pugi::xml_node& node,
                      std::initializer_list<const char*> allowed) {
    for (const pugi::xml_attribute& a : node.attributes()) {
        bool ok = false;
        for (const char* name : allowed) ok = ok || std::strcmp(a.name(), name) == 0;
        if (!ok) ctx.fail(node, std::string("unknown attribute '") + a.name() + "'");
        // XML forbids an attribute twice (pugixml keeps both; the first would win unseen).
        for (pugi::xml_attribute b = a.next_attribute(); b; b = b.next_attribute())
            if (std::strcmp(a.name(), b.name()) == 0)
                ctx.fail(node, std::string("attribute '") + a.name() + "' given twice");
    }
}

double number(const Context& ctx, const pugi::xml_node& node, const char* name) {
    const pugi::xml_attribute a = node.attribute(name);
    if (!a) ctx.fail(node, std::string("missing attribute '") + name + "'");
    double v;
    if (!io::parse_double(io::trim(a.value()), &v))
        ctx.fail(node, std::string("attribute '") + name + "' needs a finite number, got '" +
                           a.value() + "'");
    return v;
}

double number_or(const Context& ctx, const pugi::xml_node& node, const char* name,
                 double fallback) {
    return node.attribute(name) ? number(ctx, node, name) : fallback;
}

bool boolean(const Context& ctx, const pugi::xml_node& node, const char* name, bool fallback) {
    const pugi::xml_attribute a = node.attribute(name);
    if (!a) return fallback;
    const std::string v = a.value();
    if (v == "true" || v == "1") return true;
    if (v == "false" || v == "0") return false;
    ctx.fail(node, std::string("attribute '") + name + "' needs true or false (or 1 or 0), got '" +
                       v + "'");
}

Rgb color(const Context& ctx, const pugi::xml_node& node) {
    check_attributes(ctx, node, {"r", "g", "b"});
    const Rgb c{float(number(ctx, node, "r")), float(number(ctx, node, "g")),
                float(number(ctx, node, "b"))};
    if (c.r < 0 || c.g < 0 || c.b < 0) ctx.fail(node, "colour components must be >= 0");
    return c;
}

ValueRange range(const Context& ctx, const pugi::xml_node& node) {
    check_attributes(ctx, node, {"min", "max"});
    const ValueRange r{number(ctx, node, "min"), number(ctx, node, "max")};
    if (r.min > r.max) ctx.fail(node, "min must not exceed max");
    return r;
}

Shading shading(const Context& ctx, const pugi::xml_node& node) {
    check_attributes(ctx, node, {"ambient", "diffuse", "specular", "exponent"});
    Shading s;
    s.ambient = number_or(ctx, node, "ambient", s.ambient);
    s.diffuse = number_or(ctx, node, "diffuse", s.diffuse);
    s.specular = number_or(ctx, node, "specular", s.specular);
    s.exponent = number_or(ctx, node, "exponent", s.exponent);
    if (s.ambient < 0 || s.diffuse < 0 || s.specular < 0 || s.exponent < 0)
        ctx.fail(node, "shading coefficients must be >= 0");
    return s;
}

double opacity_value(const Context& ctx, const pugi::xml_node& node, const char* name) {
    const double v = number(ctx, node, name);
    if (v < 0 || v > 1) ctx.fail(node, std::string("'") + name + "' must lie in [0, 1]");
    return v;
}

// Each child element name may appear once; `seen` catches duplicates.
void once(const Context& ctx, const pugi::xml_node& child, std::set<std::string>& seen) {
    if (!seen.insert(child.name()).second)
        ctx.fail(child, std::string("<") + child.name() + "> given twice");
}

BoxItem parse_box(const Context& ctx, const pugi::xml_node& node) {
    BoxItem b;
    std::set<std::string> seen;
    for (const pugi::xml_node& c : node.children()) {
        if (c.type() != pugi::node_element) continue;
        once(ctx, c, seen);
        const std::string n = c.name();
        if (n == "density")
            b.density = range(ctx, c);
        else if (n == "gradient")
            b.gradient = range(ctx, c);
        else if (n == "emissive")
            b.emissive = color(ctx, c);
        else if (n == "diffuse")
            b.diffuse = color(ctx, c);
        else if (n == "specular")
            b.specular = color(ctx, c);
        else if (n == "glossiness") {
            check_attributes(ctx, c, {"value"});
            b.glossiness = number(ctx, c, "value");
            if (b.glossiness < 0) ctx.fail(c, "glossiness must be >= 0");
        } else if (n == "absorptivity") {
            check_attributes(ctx, c, {"value"});
            b.absorptivity = number(ctx, c, "value");
            if (b.absorptivity < 0) ctx.fail(c, "absorptivity must be >= 0");
        } else {
            ctx.fail(c,
                     "unknown element in <box>; expected density, gradient, emissive, "
                     "diffuse, specular, glossiness, absorptivity");
        }
    }
    if (!seen.count("density")) ctx.fail(node, "missing <density>");
    return b;
}

CurveItem parse_curve(const Context& ctx, const pugi::xml_node& node) {
    CurveItem curve;
    bool have_shading = false;
    for (const pugi::xml_node& c : node.children()) {
        if (c.type() != pugi::node_element) continue;
        const std::string n = c.name();
        if (n == "point") {
            check_attributes(ctx, c, {"density", "r", "g", "b", "opacity"});
            CurvePoint p;
            p.density = number(ctx, c, "density");
            p.color = {float(number(ctx, c, "r")), float(number(ctx, c, "g")),
                       float(number(ctx, c, "b"))};
            if (p.color.r < 0 || p.color.g < 0 || p.color.b < 0)
                ctx.fail(c, "colour components must be >= 0");
            p.opacity = opacity_value(ctx, c, "opacity");
            if (!curve.points.empty() && p.density < curve.points.back().density)
                ctx.fail(c, "points must be sorted by density");
            curve.points.push_back(p);
        } else if (n == "shading") {
            if (have_shading) ctx.fail(c, "<shading> given twice");
            have_shading = true;
            curve.shading = shading(ctx, c);
        } else {
            ctx.fail(c, "unknown element in <curve>; expected point, shading");
        }
    }
    if (curve.points.empty()) ctx.fail(node, "a curve needs at least one <point>");
    return curve;
}

TriangleItem parse_triangle(const Context& ctx, const pugi::xml_node& node) {
    TriangleItem t;
    t.density = number(ctx, node, "density");
    t.half_width = number(ctx, node, "half-width");
    if (t.half_width < 0) ctx.fail(node, "half-width must be >= 0");
    t.gradient_min = number_or(ctx, node, "gradient-min", 0.0);
    t.gradient_max = number_or(ctx, node, "gradient-max", 1.0);
    if (!(t.gradient_max > 0) || t.gradient_min > t.gradient_max)
        ctx.fail(node, "needs 0 < gradient-max and gradient-min <= gradient-max");
    const pugi::xml_attribute ramp = node.attribute("ramp");
    if (ramp) {
        const std::string v = ramp.value();
        if (v != "linear" && v != "constant")
            ctx.fail(node, "ramp must be 'linear' or 'constant', got '" + v + "'");
        t.ramp = v == "linear";
    }
    std::set<std::string> seen;
    for (const pugi::xml_node& c : node.children()) {
        if (c.type() != pugi::node_element) continue;
        once(ctx, c, seen);
        const std::string n = c.name();
        if (n == "color")
            t.color = color(ctx, c);
        else if (n == "opacity") {
            check_attributes(ctx, c, {"value"});
            t.opacity = opacity_value(ctx, c, "value");
        } else if (n == "shading")
            t.shading = shading(ctx, c);
        else
            ctx.fail(c, "unknown element in <triangle>; expected color, opacity, shading");
    }
    return t;
}

// The offset of the first byte that is not part of well-formed UTF-8 (RFC 3629: no overlong
// forms, no surrogates, nothing above U+10FFFF), or npos. pugixml takes bytes as they come,
// so without this check a Latin-1 description would load and be saved back as garbage.
size_t invalid_utf8_offset(const std::string& s) {
    const auto* p = reinterpret_cast<const unsigned char*>(s.data());
    const size_t n = s.size();
    size_t i = 0;
    while (i < n) {
        const unsigned char c = p[i];
        size_t len;
        unsigned char lo = 0x80, hi = 0xbf;  // allowed range of the second byte
        if (c < 0x80) {
            ++i;
            continue;
        } else if (c >= 0xc2 && c <= 0xdf) {
            len = 2;
        } else if (c >= 0xe0 && c <= 0xef) {
            len = 3;
            if (c == 0xe0) lo = 0xa0;  // overlong
            if (c == 0xed) hi = 0x9f;  // surrogates
        } else if (c >= 0xf0 && c <= 0xf4) {
            len = 4;
            if (c == 0xf0) lo = 0x90;  // overlong
            if (c == 0xf4) hi = 0x8f;  // above U+10FFFF
        } else {
            return i;
        }
        if (i + len > n || p[i + 1] < lo || p[i + 1] > hi) return i;
        for (size_t k = 2; k < len; ++k)
            if ((p[i + k] & 0xc0) != 0x80) return i;
        i += len;
    }
    return std::string::npos;
}

}  // namespace

TransferFunction parse_transfer_function(const std::string& xml, const std::string& file) {
    if (const size_t bad = invalid_utf8_offset(xml); bad != std::string::npos) {
        const int line = 1 + int(std::count(xml.begin(), xml.begin() + ptrdiff_t(bad), '\n'));
        char byte[8];
        std::snprintf(byte, sizeof byte, "0x%02x", static_cast<unsigned char>(xml[bad]));
        throw InputError(file, "line " + std::to_string(line),
                         "not valid UTF-8 (byte " + std::string(byte) + " at offset " +
                             std::to_string(bad) + "); transfer-function files are UTF-8 text");
    }
    pugi::xml_document doc;
    const pugi::xml_parse_result r =
        doc.load_buffer(xml.data(), xml.size(), pugi::parse_default, pugi::encoding_utf8);
    if (!r) {
        const int line =
            1 + int(std::count(xml.begin(), xml.begin() + std::min<ptrdiff_t>(r.offset, xml.size()),
                               '\n'));
        throw InputError(file, "line " + std::to_string(line),
                         std::string("XML does not parse: ") + r.description());
    }
    const Context ctx{file, xml};
    const pugi::xml_node root = doc.document_element();
    for (pugi::xml_node n = root.next_sibling(); n; n = n.next_sibling())
        if (n.type() == pugi::node_element)
            ctx.fail(n, "a second root element; a TF file holds one <vvis-transfer-function>");
    if (std::strcmp(root.name(), "vvis-transfer-function") != 0)
        ctx.fail(root, "expected the root element <vvis-transfer-function>");
    check_attributes(ctx, root, {"version"});
    const pugi::xml_attribute version = root.attribute("version");
    if (!version) ctx.fail(root, "missing attribute 'version'");
    if (std::string(version.value()) != std::to_string(kTransferFunctionVersion))
        ctx.fail(root, std::string("unknown version '") + version.value() + "'; this vvis reads " +
                           std::to_string(kTransferFunctionVersion));
    TransferFunction tf;
    for (const pugi::xml_node& node : root.children()) {
        if (node.type() != pugi::node_element) continue;
        const std::string n = node.name();
        TfItem item;
        if (n == "box") {
            check_attributes(ctx, node, {"description", "enabled"});
            item.shape = parse_box(ctx, node);
        } else if (n == "curve") {
            check_attributes(ctx, node, {"description", "enabled"});
            item.shape = parse_curve(ctx, node);
        } else if (n == "triangle") {
            check_attributes(ctx, node,
                             {"description", "enabled", "density", "half-width", "gradient-min",
                              "gradient-max", "ramp"});
            item.shape = parse_triangle(ctx, node);
        } else {
            ctx.fail(node, "unknown element; expected box, curve or triangle");
        }
        item.description = node.attribute("description").value();
        item.enabled = boolean(ctx, node, "enabled", true);
        tf.items.push_back(std::move(item));
    }
    tf.validate(file);
    return tf;
}

TransferFunction load_transfer_function(const std::string& path) {
    const std::vector<uint8_t> bytes = io::read_file(path, 64u << 20);
    return parse_transfer_function(std::string(bytes.begin(), bytes.end()), path);
}

namespace {
std::string num(double v) {
    return io::format_exact(v);
}
std::string num(float v) {
    return io::format_exact(v);
}
void set(pugi::xml_node n, const char* name, double v) {
    n.append_attribute(name) = num(v).c_str();
}
void set_color(pugi::xml_node parent, const char* name, const Rgb& c) {
    pugi::xml_node n = parent.append_child(name);
    n.append_attribute("r") = num(c.r).c_str();
    n.append_attribute("g") = num(c.g).c_str();
    n.append_attribute("b") = num(c.b).c_str();
}
void set_shading(pugi::xml_node parent, const Shading& s) {
    pugi::xml_node n = parent.append_child("shading");
    set(n, "ambient", s.ambient);
    set(n, "diffuse", s.diffuse);
    set(n, "specular", s.specular);
    set(n, "exponent", s.exponent);
}
void set_range(pugi::xml_node parent, const char* name, const ValueRange& r) {
    pugi::xml_node n = parent.append_child(name);
    set(n, "min", r.min);
    set(n, "max", r.max);
}
struct StringWriter : pugi::xml_writer {
    std::string out;
    void write(const void* data, size_t size) override {
        out.append(static_cast<const char*>(data), size);
    }
};
}  // namespace

std::string transfer_function_to_xml(const TransferFunction& tf) {
    pugi::xml_document doc;
    pugi::xml_node root = doc.append_child("vvis-transfer-function");
    root.append_attribute("version") = kTransferFunctionVersion;
    for (const TfItem& item : tf.items) {
        const char* kind = std::holds_alternative<BoxItem>(item.shape)     ? "box"
                           : std::holds_alternative<CurveItem>(item.shape) ? "curve"
                                                                           : "triangle";
        pugi::xml_node n = root.append_child(kind);
        n.append_attribute("description") = item.description.c_str();
        n.append_attribute("enabled") = item.enabled ? "true" : "false";
        if (const auto* b = std::get_if<BoxItem>(&item.shape)) {
            set_range(n, "density", b->density);
            set_range(n, "gradient", b->gradient);
            set_color(n, "emissive", b->emissive);
            set_color(n, "diffuse", b->diffuse);
            set_color(n, "specular", b->specular);
            set(n.append_child("glossiness"), "value", b->glossiness);
            set(n.append_child("absorptivity"), "value", b->absorptivity);
        } else if (const auto* c = std::get_if<CurveItem>(&item.shape)) {
            for (const CurvePoint& p : c->points) {
                pugi::xml_node pn = n.append_child("point");
                set(pn, "density", p.density);
                pn.append_attribute("r") = num(p.color.r).c_str();
                pn.append_attribute("g") = num(p.color.g).c_str();
                pn.append_attribute("b") = num(p.color.b).c_str();
                set(pn, "opacity", p.opacity);
            }
            set_shading(n, c->shading);
        } else {
            const auto& t = std::get<TriangleItem>(item.shape);
            set(n, "density", t.density);
            set(n, "half-width", t.half_width);
            set(n, "gradient-min", t.gradient_min);
            set(n, "gradient-max", t.gradient_max);
            n.append_attribute("ramp") = t.ramp ? "linear" : "constant";
            set_color(n, "color", t.color);
            set(n.append_child("opacity"), "value", t.opacity);
            set_shading(n, t.shading);
        }
    }
    StringWriter w;
    doc.save(w, "  ", pugi::format_default, pugi::encoding_utf8);
    return w.out;
}

void save_transfer_function(const TransferFunction& tf, const std::string& path) {
    const std::string xml = transfer_function_to_xml(tf);
    io::write_file_atomic(path,
                          [&](std::FILE* f) { io::write_bytes(f, xml.data(), xml.size(), path); });
}

}  // namespace vvis
