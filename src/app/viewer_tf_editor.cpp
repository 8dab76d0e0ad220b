// The transfer-function editor (vvis manual chapter 4): the 2D histogram (sqrt gradient
// length on x, density on y, origin lower left, white = empty, black = the largest count,
// on a log scale, as the manual's 4.2.1 and `vvis histogram --2d`) with every box in
// its emissive colour, rectangles dragged on it become elements; the element list (order
// = first fit); curve points over the 1D histogram; triangle widgets; the material editor
// with a preview sphere. It edits a TransferFunction value (edited_tf_) and hands it to
// set_tf, never GL state.
#include <imgui.h>

#include <algorithm>
#include <cmath>
#include <cstring>

#include "app/tf_edit.h"
#include "app/viewer_app.h"
#include "classify/tf_xml.h"
#include "core/generators.h"
#include "cpu/registry.h"

namespace vvis::app {

namespace {

constexpr float kHistogramSize = 256;

ImU32 colour_of(const TfItem& item) {
    Rgb c{1, 1, 1};
    if (const auto* b = std::get_if<BoxItem>(&item.shape)) {
        const float m = std::max({b->emissive.r, b->emissive.g, b->emissive.b, 1e-6f});
        c = {b->emissive.r / m, b->emissive.g / m, b->emissive.b / m};
        if (m <= 1e-6f) c = b->diffuse;
    } else if (const auto* t = std::get_if<TriangleItem>(&item.shape)) {
        c = t->color;
    }
    return IM_COL32(int(255 * std::clamp(c.r, 0.f, 1.f)), int(255 * std::clamp(c.g, 0.f, 1.f)),
                    int(255 * std::clamp(c.b, 0.f, 1.f)), 255);
}

// An outline on the white histogram: the element's colour, or dark grey where that colour
// is too light to see.
ImU32 outline_of(const TfItem& item) {
    const ImU32 c = colour_of(item);
    const int r = int(c & 0xFF), g = int((c >> 8) & 0xFF), b = int((c >> 16) & 0xFF);
    return 0.299 * r + 0.587 * g + 0.114 * b > 200 ? IM_COL32(70, 70, 70, 255) : c;
}

// The density range an element covers on the 1D histogram's axis: a box's, a triangle's
// widest, a curve's points with opacity.
bool density_extent(const TfItem& item, double* lo, double* hi) {
    if (const auto* b = std::get_if<BoxItem>(&item.shape)) {
        *lo = b->density.min, *hi = b->density.max;
        return true;
    }
    if (const auto* t = std::get_if<TriangleItem>(&item.shape)) {
        *lo = t->density - t->half_width, *hi = t->density + t->half_width;
        return true;
    }
    const auto& c = std::get<CurveItem>(item.shape);
    bool any = false;
    for (size_t k = 0; k < c.points.size(); ++k) {
        // A point with opacity, or the segments next to one, are visible.
        const bool on = c.points[k].opacity > 0 || (k > 0 && c.points[k - 1].opacity > 0) ||
                        (k + 1 < c.points.size() && c.points[k + 1].opacity > 0);
        if (!on) continue;
        *lo = any ? std::min(*lo, c.points[k].density) : c.points[k].density;
        *hi = any ? std::max(*hi, c.points[k].density) : c.points[k].density;
        any = true;
    }
    return any;
}

const char* kind_of(const TfItem& item) {
    if (std::holds_alternative<BoxItem>(item.shape)) return "box";
    if (std::holds_alternative<CurveItem>(item.shape)) return "curve";
    return "triangle";
}

}  // namespace

void Viewer::upload_histograms() {
    // The picture `vvis histogram --2d` writes: white = empty, darker = more voxels.
    Grey8Image g = render_histogram_2d(histogram_2d_);
    Image im(g.width, g.height);
    for (int y = 0; y < g.height; ++y)
        for (int x = 0; x < g.width; ++x) {
            const float v = g.at(x, y) / 255.0f;
            im.set(x, y, v, v, v, 1);
        }
    histogram_texture_ = gl::upload_image(im);
}

void Viewer::create_element(double x0, double y0, double x1, double y1) {
    const auto c = [](double v) { return std::clamp(v, 0.0, 1.0); };
    BoxItem b;
    // x is sqrt(gradient / max) on the picture's axis.
    b.gradient = {c(std::min(x0, x1)) * c(std::min(x0, x1)),
                  c(std::max(x0, x1)) * c(std::max(x0, x1))};
    b.density = {c(std::min(y0, y1)), c(std::max(y0, y1))};
    b.emissive = {0.05f, 0.04f, 0.02f};
    b.diffuse = {0.5f, 0.45f, 0.4f};
    b.specular = {0.2f, 0.2f, 0.2f};
    b.absorptivity = 0.1;
    TfItem item;
    char name[64];
    std::snprintf(name, sizeof name, "element %zu", edited_tf_.items.size() + 1);
    item.description = name;
    item.shape = b;
    pending_ = item;
    editing_ = -1;
    render_material_preview();
}

void Viewer::confirm_element(bool ok) {
    if (!pending_) return;
    if (ok) {
        // On top: the renderer uses the first element that fits (4.3.4), so the region
        // just marked shows as marked; Up and Down reorder it.
        edited_tf_.items.insert(edited_tf_.items.begin(), *pending_);
        selected_ = 0;
        if (!manual_apply_) set_tf(edited_tf_);
    }
    pending_.reset();
}

TfItem* Viewer::edited_item() {
    if (pending_) return &*pending_;
    if (editing_ >= 0 && size_t(editing_) < edited_tf_.items.size())
        return &edited_tf_.items[size_t(editing_)];
    return nullptr;
}

void Viewer::render_material_preview() {
    const TfItem* edited = edited_item();
    if (!edited) return;
    // A sphere whose densities cover the element's range, shaded by that element alone.
    static const Volume sphere = make_test_sphere(32);
    TransferFunction tf;
    TfItem item = *edited;
    item.enabled = true;
    if (auto* b = std::get_if<BoxItem>(&item.shape)) {
        b->density = {0.02, 1.0};
        b->gradient = {0.0, 1.0};
    }
    tf.items.push_back(item);
    try {
        const Scene scene = prepare_scene(sphere, tf);
        View v;
        v.width = v.height = 96;
        v.azimuth = 30;
        v.elevation = 20;
        RenderSettings s;
        const Image im = create_renderer("raycast-1")->render(scene, v, s, nullptr);
        preview_texture_ = gl::upload_image(im);
    } catch (const std::exception& e) {
        show_error(e.what());
    }
}

void Viewer::draw_tf_editor() {
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(std::max(0.0f, display.x - 560), 24), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(560, std::min(600.0f, display.y - 30)), ImGuiCond_FirstUseEver);
    if (!ImGui::Begin("Transfer function", &show_tf_editor_)) {
        ImGui::End();
        return;
    }
    bool changed = false;
    // 2D histogram with the boxes.
    const ImVec2 origin = ImGui::GetCursorScreenPos();
    const ImVec2 size(kHistogramSize, kHistogramSize);
    ImGui::Image(reinterpret_cast<ImTextureID>(uintptr_t(histogram_texture_.name())), size,
                 ImVec2(0, 1), ImVec2(1, 0));  // GL row 0 is the bottom
    const bool hovered = ImGui::IsItemHovered();
    ImDrawList* dl = ImGui::GetWindowDrawList();
    // Density runs over the histograms' range (the data's own values: for a 16-bit scan
    // that uses a small part of its type's range, that part), bottom to top.
    const DensityRange& range = histogram_2d_.range;
    const auto to_screen = [&](double gx, double density) {
        return ImVec2(origin.x + float(gx) * size.x,
                      origin.y + float(1 - range.fraction(density)) * size.y);
    };
    for (size_t i = edited_tf_.items.size(); i-- > 0;) {
        const TfItem& it = edited_tf_.items[i];
        if (const auto* b = std::get_if<BoxItem>(&it.shape)) {
            const ImVec2 a = to_screen(std::sqrt(b->gradient.min), b->density.max);
            const ImVec2 c = to_screen(std::sqrt(b->gradient.max), b->density.min);
            const ImU32 col = colour_of(it);
            dl->AddRectFilled(a, c, (col & 0x00FFFFFF) | (it.enabled ? 0x60000000 : 0x20000000));
            dl->AddRect(a, c, int(i) == selected_ ? IM_COL32(0, 0, 0, 255) : outline_of(it), 0, 0,
                        int(i) == selected_ ? 3.0f : 1.0f);
        } else if (const auto* t = std::get_if<TriangleItem>(&it.shape)) {
            // The region |d - apex| <= half_width g / gradient_max for g in [gradient_min,
            // gradient_max] (classify): on the sqrt axis its sides are parabolas.
            constexpr int kSteps = 24;
            ImVec2 outline[2 * (kSteps + 1)];
            const double x0 = std::sqrt(std::max(0.0, t->gradient_min)),
                         x1 = std::sqrt(std::max(0.0, t->gradient_max));
            for (int k = 0; k <= kSteps; ++k) {
                const double x = x0 + (x1 - x0) * k / kSteps;
                const double w = t->gradient_max > 0 ? t->half_width * x * x / t->gradient_max : 0;
                outline[k] = to_screen(x, t->density + w);
                outline[2 * kSteps + 1 - k] = to_screen(x, t->density - w);
            }
            dl->AddPolyline(outline, 2 * (kSteps + 1),
                            int(i) == selected_ ? IM_COL32(0, 0, 0, 255) : outline_of(it),
                            ImDrawFlags_Closed, int(i) == selected_ ? 3.0f : 1.5f);
        }
    }
    if (pending_)  // the new element's box, until OK or Cancel
        if (const auto* b = std::get_if<BoxItem>(&pending_->shape))
            dl->AddRect(to_screen(std::sqrt(b->gradient.min), b->density.max),
                        to_screen(std::sqrt(b->gradient.max), b->density.min),
                        IM_COL32(0, 90, 255, 255), 0, 0, 2.0f);
    const ImVec2 mouse = ImGui::GetMousePos();
    const double mx = std::clamp((mouse.x - origin.x) / size.x, 0.0f, 1.0f);
    const double my = std::clamp(1 - (mouse.y - origin.y) / size.y, 0.0f, 1.0f);
    const double mouse_density = std::clamp(range.at(my), 0.0, 1.0);
    if (hovered) {
        // The element list and the material editor give gradients normalised by the
        // largest gradient length (0..1): the readout gives both.
        const double gn = mx * mx;
        const int db = std::min(int(my * histogram_2d_.density_bins),
                                histogram_2d_.density_bins - 1),
                  gb = std::min(int(mx * histogram_2d_.gradient_bins),
                                histogram_2d_.gradient_bins - 1);
        const long long n =
            histogram_2d_.counts.empty() ? 0 : (long long)histogram_2d_.count(db, gb);
        ImGui::SetTooltip(
            "density %.4g (%.5g data units)\ngradient length %.4f of the largest (%.4g per "
            "unit length)\n%lld voxels in this bin",
            mouse_density, histogram_.to_data_units(mouse_density), gn,
            gn * histogram_2d_.gradient_max, n);
        if (ImGui::IsMouseClicked(0)) {
            drag_on_histogram_ = true;
            drag_x0_ = mx;
            drag_y0_ = mouse_density;
        }
    }
    if (drag_on_histogram_) {
        dl->AddRect(to_screen(drag_x0_, drag_y0_), to_screen(mx, mouse_density),
                    IM_COL32(0, 90, 255, 255), 0, 0, 2.0f);
        if (ImGui::IsMouseReleased(0)) {
            drag_on_histogram_ = false;
            if (std::fabs(mx - drag_x0_) > 0.01 &&
                std::fabs(range.fraction(mouse_density) - range.fraction(drag_y0_)) > 0.01)
                create_element(drag_x0_, drag_y0_, mx, mouse_density);
        }
    }
    ImGui::SameLine();
    // 1D histogram with the curve points (log counts), density along x.
    ImGui::BeginGroup();
    {
        const ImVec2 o = ImGui::GetCursorScreenPos();
        const ImVec2 s(256, 120);
        ImGui::InvisibleButton("histogram-1d", s);
        const bool hover_1d = ImGui::IsItemHovered();
        const DensityRange& r1 = histogram_.range;
        const auto x_of = [&](double density) { return o.x + float(r1.fraction(density)) * s.x; };
        const auto y_of = [&](double opacity) { return o.y + float(1 - opacity) * s.y; };
        if (hover_1d && histogram_.bins() > 0) {
            const double f = std::clamp((ImGui::GetMousePos().x - o.x) / s.x, 0.0f, 1.0f);
            const double d = std::clamp(r1.at(f), 0.0, 1.0);
            const int b = std::min(int(f * histogram_.bins()), histogram_.bins() - 1);
            ImGui::SetTooltip("density %.4g (%.5g data units)\n%lld voxels in this bin", d,
                              histogram_.to_data_units(d), (long long)histogram_.counts[size_t(b)]);
        }
        dl->AddRectFilled(o, ImVec2(o.x + s.x, o.y + s.y), IM_COL32(20, 20, 20, 255));
        const double top = std::log1p(double(std::max<int64_t>(1, histogram_.max_count())));
        for (int b = 0; b < histogram_.bins(); ++b) {
            const float h = float(std::log1p(double(histogram_.counts[size_t(b)])) / top) * s.y;
            const float x = o.x + s.x * b / histogram_.bins();
            dl->AddLine(ImVec2(x, o.y + s.y), ImVec2(x, o.y + s.y - h),
                        IM_COL32(150, 150, 150, 255));
        }
        for (size_t i = 0; i < edited_tf_.items.size(); ++i) {
            auto* curve = std::get_if<CurveItem>(&edited_tf_.items[i].shape);
            if (!curve) continue;
            for (size_t k = 0; k < curve->points.size(); ++k) {
                const CurvePoint& p = curve->points[k];
                const ImVec2 at(x_of(p.density), y_of(p.opacity));
                if (k > 0) {
                    const CurvePoint& q = curve->points[k - 1];
                    dl->AddLine(ImVec2(x_of(q.density), y_of(q.opacity)), at,
                                IM_COL32(255, 200, 0, 255));
                }
                const bool grabbed = int(i) == selected_ && int(k) == dragged_point_;
                dl->AddCircleFilled(at, grabbed ? 6.0f : 4.0f, IM_COL32(255, 200, 0, 255));
            }
            // A click on a point grabs it, a click elsewhere adds one there, a drag moves
            // the grabbed point, a right click removes the point under the mouse
            // (app/tf_edit.h). It used to add a point at every click, so a drag meant to move
            // a point added one and moved that.
            if (int(i) != selected_) continue;
            const ImVec2 m = ImGui::GetMousePos();
            const double d = std::clamp(r1.at((m.x - o.x) / s.x), 0.0, 1.0);
            const double a = std::clamp(1 - (m.y - o.y) / s.y, 0.0f, 1.0f);
            constexpr float kPickPixels = 6;  // the drawn points' radius, and a little more
            const double rd = kPickPixels / s.x * (r1.hi - r1.lo), ra = kPickPixels / s.y;
            if (hover_1d && ImGui::IsMouseClicked(0)) {
                int k = pick_curve_point(*curve, d, a, rd, ra);
                if (k < 0) k = int(add_curve_point(*curve, d, a));
                dragged_point_ = k;
                changed = true;
            } else if (dragged_point_ >= 0 && ImGui::IsMouseDown(0)) {
                move_curve_point(*curve, size_t(dragged_point_), d, a);
                changed = true;
            } else if (hover_1d && ImGui::IsMouseClicked(1) && curve->points.size() > 1) {
                const int k = pick_curve_point(*curve, d, a, rd, ra);
                if (k >= 0) {
                    curve->points.erase(curve->points.begin() + k);
                    changed = true;
                }
            }
            if (!ImGui::IsMouseDown(0)) dragged_point_ = -1;
        }
        // Below the histogram, each element as a little box over its density range (vvis
        // manual 4.2.2), the selected one with a black border; a click selects. Elements
        // share a row where they do not overlap.
        {
            constexpr int kRows = 4;
            constexpr float kRowHeight = 9;
            const ImVec2 so = ImGui::GetCursorScreenPos();
            const ImVec2 ss(s.x, kRows * kRowHeight + 2);
            ImGui::InvisibleButton("elements-1d", ss);
            const bool clicked = ImGui::IsItemClicked(0);
            const ImVec2 m = ImGui::GetMousePos();
            dl->AddRectFilled(so, ImVec2(so.x + ss.x, so.y + ss.y), IM_COL32(235, 235, 235, 255));
            double row_end[kRows];
            for (double& r : row_end) r = -1;
            for (size_t i = 0; i < edited_tf_.items.size(); ++i) {
                const TfItem& it = edited_tf_.items[i];
                double lo = 0, hi = 0;
                if (!density_extent(it, &lo, &hi)) continue;
                lo = std::clamp(r1.fraction(lo), 0.0, 1.0);  // on the histogram's axis
                hi = std::clamp(r1.fraction(hi), lo, 1.0);
                int row = 0;
                while (row + 1 < kRows && row_end[row] >= lo) ++row;
                row_end[row] = std::max(row_end[row], hi);
                const ImVec2 a(so.x + float(lo) * ss.x, so.y + 1 + row * kRowHeight);
                const ImVec2 b(std::max(a.x + 3, so.x + float(hi) * ss.x), a.y + kRowHeight - 2);
                const ImU32 col = colour_of(it);
                dl->AddRectFilled(a, b,
                                  (col & 0x00FFFFFF) | (it.enabled ? 0xD0000000 : 0x50000000));
                const bool sel = int(i) == selected_;
                dl->AddRect(a, b, sel ? IM_COL32(0, 0, 0, 255) : outline_of(it), 0, 0,
                            sel ? 2.0f : 1.0f);
                if (clicked && m.x >= a.x && m.x <= b.x && m.y >= a.y && m.y <= b.y)
                    selected_ = int(i);
            }
        }
        if (ImGui::Button("Add curve")) {
            TfItem it;
            it.description = "curve";
            CurveItem cv;
            cv.points = {CurvePoint{std::clamp(r1.at(0.3), 0.0, 1.0), {1, 1, 1}, 0},
                         CurvePoint{std::clamp(r1.at(0.6), 0.0, 1.0), {1, 1, 1}, 0.5}};
            it.shape = cv;
            edited_tf_.items.push_back(it);
            selected_ = int(edited_tf_.items.size()) - 1;
            changed = true;
        }
        ImGui::SameLine();
        if (ImGui::Button("Add triangle")) {
            TfItem it;
            it.description = "triangle";
            TriangleItem t;  // in the middle of the data's densities
            t.density = std::clamp(r1.at(0.5), 0.0, 1.0);
            t.half_width = 0.05 * (r1.hi - r1.lo);
            it.shape = t;
            edited_tf_.items.push_back(it);
            selected_ = int(edited_tf_.items.size()) - 1;
            changed = true;
        }
        ImGui::Checkbox("manual", &manual_apply_);
        if (manual_apply_) {
            ImGui::SameLine();
            if (ImGui::Button("Apply")) set_tf(edited_tf_);
        }
        ImGui::InputText("TF file", tf_path_buffer_, sizeof tf_path_buffer_);
        if (ImGui::Button("Open")) open_tf(tf_path_buffer_);
        ImGui::SameLine();
        // Save: to the file the TF came from or was last saved to; without one, as Save As.
        if (ImGui::Button("Save"))
            save_tf(tf_path_.empty() ? std::string(tf_path_buffer_) : tf_path_);
        ImGui::SameLine();
        if (ImGui::Button("Save As")) save_tf(tf_path_buffer_);
        ImGui::SameLine();
        // The user's TF stays when another volume is opened; this gives the volume's own.
        if (ImGui::Button("Automatic")) use_automatic_tf();
    }
    ImGui::EndGroup();

    // The element list: order is first fit.
    // The description takes what the fixed columns leave, so the buttons stay in view.
    const ImVec2 list_top = ImGui::GetCursorScreenPos();
    if (ImGui::BeginTable("elements", 6, ImGuiTableFlags_Borders | ImGuiTableFlags_RowBg)) {
        ImGui::TableSetupColumn("on", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn("description", ImGuiTableColumnFlags_WidthStretch);
        ImGui::TableSetupColumn("kind", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn("density", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn("gradient", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableSetupColumn("", ImGuiTableColumnFlags_WidthFixed);
        ImGui::TableHeadersRow();
        int move = 0, remove = -1, which = -1;
        for (size_t i = 0; i < edited_tf_.items.size(); ++i) {
            TfItem& it = edited_tf_.items[i];
            ImGui::PushID(int(i));
            ImGui::TableNextRow();
            ImGui::TableNextColumn();
            changed |= ImGui::Checkbox("##on", &it.enabled);
            ImGui::TableNextColumn();
            if (ImGui::Selectable(
                    it.description.c_str(), selected_ == int(i),
                    ImGuiSelectableFlags_SpanAllColumns | ImGuiSelectableFlags_AllowItemOverlap))
                selected_ = int(i);
            ImGui::TableNextColumn();
            ImGui::TextUnformatted(kind_of(it));
            ImGui::TableNextColumn();
            if (const auto* b = std::get_if<BoxItem>(&it.shape)) {
                ImGui::Text("%.4g..%.4g", b->density.min, b->density.max);
                ImGui::TableNextColumn();
                ImGui::Text("%.3f..%.3f", b->gradient.min, b->gradient.max);
            } else if (const auto* t = std::get_if<TriangleItem>(&it.shape)) {
                ImGui::Text("%.4g +- %.3g", t->density, t->half_width);
                ImGui::TableNextColumn();
                ImGui::Text("%.3f..%.3f", t->gradient_min, t->gradient_max);
            } else {
                ImGui::TextUnformatted("-");
                ImGui::TableNextColumn();
                ImGui::TextUnformatted("-");
            }
            ImGui::TableNextColumn();
            if (ImGui::SmallButton("Up")) move = -1, which = int(i);
            ImGui::SameLine();
            if (ImGui::SmallButton("Down")) move = 1, which = int(i);
            ImGui::SameLine();
            if (ImGui::SmallButton("Edit")) {
                pending_.reset();  // a new element not confirmed is dropped
                editing_ = selected_ = int(i);
                render_material_preview();
            }
            ImGui::SameLine();
            if (ImGui::SmallButton("Delete")) remove = int(i);
            ImGui::PopID();
        }
        ImGui::EndTable();
        const int n = int(edited_tf_.items.size());
        if (which >= 0 && which + move >= 0 && which + move < n) {
            std::swap(edited_tf_.items[size_t(which)], edited_tf_.items[size_t(which + move)]);
            selected_ = which + move;
            changed = true;
        }
        if (remove >= 0) {
            edited_tf_.items.erase(edited_tf_.items.begin() + remove);
            selected_ = editing_ = -1;
            changed = true;
        }
    }
    // A right click anywhere on the list (vvis manual 4.3.8): enable or disable all.
    const ImVec2 list_bottom(list_top.x + ImGui::GetContentRegionAvail().x,
                             ImGui::GetCursorScreenPos().y);
    if (ImGui::IsMouseReleased(1) && ImGui::IsMouseHoveringRect(list_top, list_bottom) &&
        ImGui::IsWindowHovered())
        ImGui::OpenPopup("elements-menu");
    if (ImGui::BeginPopup("elements-menu")) {
        if (ImGui::MenuItem("Enable all"))
            for (TfItem& x : edited_tf_.items) x.enabled = true, changed = true;
        if (ImGui::MenuItem("Disable all"))
            for (TfItem& x : edited_tf_.items) x.enabled = false, changed = true;
        ImGui::EndPopup();
    }
    if (ImGui::Button("Clear")) {
        edited_tf_.items.clear();
        selected_ = editing_ = -1;
        changed = true;
    }
    if (changed && !manual_apply_) set_tf(edited_tf_);
    ImGui::End();
}

void Viewer::draw_material_editor() {
    TfItem* edited = edited_item();
    if (!edited) {
        editing_ = -1;
        return;
    }
    const bool is_new = pending_.has_value();
    bool open = true;
    const ImVec2 display = ImGui::GetIO().DisplaySize;
    ImGui::SetNextWindowPos(ImVec2(8, std::max(24.0f, display.y - 430)), ImGuiCond_FirstUseEver);
    ImGui::SetNextWindowSize(ImVec2(380, 440), ImGuiCond_FirstUseEver);
    // One window for both; the title says which (the ### part keeps its place and size).
    ImGui::Begin(is_new ? "Material (new element)###material" : "Material###material", &open);
    TfItem& it = *edited;
    bool changed = false;
    char desc[256];
    std::snprintf(desc, sizeof desc, "%s", it.description.c_str());
    if (ImGui::InputText("description", desc, sizeof desc)) {
        it.description = desc;
        changed = true;
    }
    // Densities over the data's own range (as the histograms), gradients over [0, 1].
    const DensityRange data = histogram_.range;
    const float dlo = float(std::max(0.0, data.lo)), dhi = float(std::min(1.0, data.hi));
    const auto range = [&](const char* label, ValueRange& r, float lo_bound, float hi_bound) {
        float lo = float(r.min), hi = float(r.max);
        if (ImGui::DragFloatRange2(label, &lo, &hi, 0.002f * (hi_bound - lo_bound), lo_bound,
                                   hi_bound, "%.4g")) {
            r = {decimal_of(std::min(lo, hi)), decimal_of(std::max(lo, hi))};
            changed = true;
        }
    };
    if (auto* b = std::get_if<BoxItem>(&it.shape)) {
        range("density", b->density, dlo, dhi);
        range("gradient", b->gradient, 0, 1);
        changed |= ImGui::ColorEdit3("emissive", &b->emissive.r, ImGuiColorEditFlags_Float);
        changed |= ImGui::ColorEdit3("diffuse", &b->diffuse.r, ImGuiColorEditFlags_Float);
        changed |= ImGui::ColorEdit3("specular", &b->specular.r, ImGuiColorEditFlags_Float);
        float gloss = float(b->glossiness), absorb = float(b->absorptivity);
        if (ImGui::SliderFloat("glossiness", &gloss, 1, 200))
            b->glossiness = decimal_of(gloss), changed = true;
        if (ImGui::SliderFloat("absorptivity", &absorb, 0, 10, "%.4f",
                               ImGuiSliderFlags_Logarithmic))
            b->absorptivity = decimal_of(absorb), changed = true;
    } else if (auto* t = std::get_if<TriangleItem>(&it.shape)) {
        float d = float(t->density), w = float(t->half_width), o = float(t->opacity);
        if (ImGui::SliderFloat("apex density", &d, dlo, dhi, "%.4g"))
            t->density = decimal_of(d), changed = true;
        if (ImGui::SliderFloat("half width", &w, 0.001f * (dhi - dlo), 0.5f * (dhi - dlo), "%.4g"))
            t->half_width = decimal_of(w), changed = true;
        if (ImGui::SliderFloat("opacity", &o, 0, 1)) t->opacity = decimal_of(o), changed = true;
        float glo = float(t->gradient_min), ghi = float(t->gradient_max);
        if (ImGui::DragFloatRange2("gradient", &glo, &ghi, 0.002f, 0.0f, 1.0f, "%.3f")) {
            // classify needs gradient_max > 0 (the width grows as g / gradient_max)
            t->gradient_max = std::max({decimal_of(glo), decimal_of(ghi), 1e-3});
            t->gradient_min = std::min(decimal_of(std::min(glo, ghi)), t->gradient_max);
            changed = true;
        }
        changed |= ImGui::ColorEdit3("colour", &t->color.r, ImGuiColorEditFlags_Float);
        changed |= ImGui::Checkbox("ramp", &t->ramp);
    } else if (auto* c = std::get_if<CurveItem>(&it.shape)) {
        ImGui::Text("%zu points: click on the 1D histogram to add, drag to move,",
                    c->points.size());
        ImGui::TextUnformatted("right-click to remove (select the curve first)");
        for (size_t k = 0; k < c->points.size(); ++k) {
            ImGui::PushID(int(k));
            changed |= ImGui::ColorEdit3("colour", &c->points[k].color.r,
                                         ImGuiColorEditFlags_Float | ImGuiColorEditFlags_NoInputs);
            ImGui::PopID();
        }
    }
    ImGui::TextUnformatted("preview");
    ImGui::Image(reinterpret_cast<ImTextureID>(uintptr_t(preview_texture_.name())), ImVec2(96, 96),
                 ImVec2(0, 1), ImVec2(1, 0));
    if (changed) {
        render_material_preview();
        if (!is_new && !manual_apply_) set_tf(edited_tf_);
    }
    bool ok = false, cancel = !open;  // closing the window of a new element cancels it
    if (is_new) {
        ok = ImGui::Button("OK");
        ImGui::SameLine();
        cancel |= ImGui::Button("Cancel");
    }
    ImGui::End();
    if (is_new && (ok || cancel)) confirm_element(ok);
    if (!open) editing_ = -1;
}

}  // namespace vvis::app
