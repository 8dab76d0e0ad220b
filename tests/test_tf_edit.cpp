// The TF editor's curve-point editing (src/app/tf_edit.h), apart from the GUI.
#include <gtest/gtest.h>

#include "app/tf_edit.h"

namespace vvis {
namespace {

CurveItem three_points() {
    CurveItem c;
    c.points = {CurvePoint{0.2, {1, 0, 0}, 0.1}, CurvePoint{0.5, {0, 1, 0}, 0.6},
                CurvePoint{0.8, {0, 0, 1}, 0.3}};
    return c;
}

TEST(TfEdit, AClickOnAPointGrabsItAndAClickElsewhereMissesEveryPoint) {
    const CurveItem c = three_points();
    const double rd = 0.02, ra = 0.05;  // a few pixels
    EXPECT_EQ(app::pick_curve_point(c, 0.505, 0.62, rd, ra), 1);
    EXPECT_EQ(app::pick_curve_point(c, 0.19, 0.08, rd, ra), 0);
    EXPECT_EQ(app::pick_curve_point(c, 0.5, 0.2, rd, ra), -1) << "below the point, not on it";
    EXPECT_EQ(app::pick_curve_point(c, 0.35, 0.35, rd, ra), -1);
}

TEST(TfEdit, DraggingAPointMovesItAndAddsNone) {
    // What a press on point 1 and a drag to the right do (the editor's sequence): the bug
    // was a press that added a point at the mouse and a drag that then moved that one.
    CurveItem c = three_points();
    int k = app::pick_curve_point(c, 0.5, 0.6, 0.02, 0.05);
    ASSERT_EQ(k, 1);
    for (int i = 0; i <= 20; ++i) app::move_curve_point(c, size_t(k), 0.5 + 0.01 * i, 0.9);
    ASSERT_EQ(c.points.size(), 3u);
    EXPECT_NEAR(c.points[1].density, 0.7, 1e-9);
    EXPECT_DOUBLE_EQ(c.points[1].opacity, 0.9);
    EXPECT_EQ(c.points[1].color.g, 1.0f) << "the same point";
    // Past its neighbour it stops at the neighbour's density: points never pass each other.
    app::move_curve_point(c, 1, 0.95, 1.7);
    EXPECT_DOUBLE_EQ(c.points[1].density, 0.8);
    EXPECT_DOUBLE_EQ(c.points[1].opacity, 1.0);
    app::move_curve_point(c, 0, -3, -1);
    EXPECT_DOUBLE_EQ(c.points[0].density, 0.0);
    EXPECT_DOUBLE_EQ(c.points[0].opacity, 0.0);
    app::move_curve_point(c, 7, 0.5, 0.5);  // no such point: nothing
    EXPECT_EQ(c.points.size(), 3u);
}

TEST(TfEdit, AnAddedPointGoesInOrderWithItsNeighboursColour) {
    CurveItem c = three_points();
    const size_t k = app::add_curve_point(c, 0.65, 0.4);
    ASSERT_EQ(k, 2u);
    ASSERT_EQ(c.points.size(), 4u);
    for (size_t i = 1; i < c.points.size(); ++i)
        EXPECT_LE(c.points[i - 1].density, c.points[i].density);
    EXPECT_NEAR(c.points[2].color.g, 0.5f, 1e-6);  // halfway from green to blue
    EXPECT_NEAR(c.points[2].color.b, 0.5f, 1e-6);
    EXPECT_EQ(app::add_curve_point(c, 0.05, 0.1), 0u);
    EXPECT_EQ(c.points[0].color.r, 1.0f) << "before the first: the first's colour";
    CurveItem empty;
    EXPECT_EQ(app::add_curve_point(empty, 2, 2), 0u);
    EXPECT_DOUBLE_EQ(empty.points[0].density, 1.0);
    EXPECT_DOUBLE_EQ(empty.points[0].opacity, 1.0);
}

TEST(TfEdit, WidgetFloatsBecomeTheirShortestDecimal) {
    EXPECT_EQ(app::decimal_of(0.3f), 0.3);
    EXPECT_NE(double(0.3f), 0.3) << "what a plain conversion gives";
    EXPECT_EQ(app::decimal_of(1e-3f), 1e-3);
    EXPECT_EQ(app::decimal_of(0.0f), 0.0);
    EXPECT_EQ(float(app::decimal_of(0.123456789f)), 0.123456789f) << "the same float";
}

}  // namespace
}  // namespace vvis
