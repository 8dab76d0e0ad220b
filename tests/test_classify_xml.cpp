#include <gtest/gtest.h>

#include <random>

#include "classify/tf_xml.h"
#include "core/error.h"
#include "test_util.h"

namespace vvis {

static const char* kExample = R"(<?xml version="1.0"?>
<vvis-transfer-function version="1">
  <box description="skin" enabled="true">
    <density min="0.20" max="0.35"/>
    <gradient min="0.05" max="1.00"/>
    <emissive r="0" g="0" b="0"/>
    <diffuse r="0.9" g="0.6" b="0.5"/>
    <specular r="0.3" g="0.3" b="0.3"/>
    <glossiness value="20"/>
    <absorptivity value="0.5"/>
  </box>
  <curve description="ramp" enabled="true">
    <point density="0.44" r="1" g="1" b="1" opacity="0"/>
    <point density="0.56" r="1" g="1" b="1" opacity="1"/>
    <shading ambient="0.2" diffuse="0.7" specular="0.3" exponent="20"/>
  </curve>
  <triangle description="boundary" enabled="false" density="0.5" half-width="0.05"
            gradient-min="0.1" gradient-max="1" ramp="linear">
    <color r="1" g="1" b="1"/>
    <opacity value="0.8"/>
    <shading ambient="0.1" diffuse="0.7" specular="0.2" exponent="100"/>
  </triangle>
</vvis-transfer-function>
)";

TEST(ClassifyXml, ParsesTheDocumentedExample) {
    const TransferFunction tf = parse_transfer_function(kExample, "example.xml");
    ASSERT_EQ(tf.items.size(), 3u);
    const auto& b = std::get<BoxItem>(tf.items[0].shape);
    EXPECT_EQ(tf.items[0].description, "skin");
    EXPECT_DOUBLE_EQ(b.density.min, 0.20);
    EXPECT_DOUBLE_EQ(b.gradient.min, 0.05);
    EXPECT_FLOAT_EQ(b.diffuse.g, 0.6f);
    EXPECT_DOUBLE_EQ(b.glossiness, 20);
    EXPECT_DOUBLE_EQ(b.absorptivity, 0.5);
    const auto& c = std::get<CurveItem>(tf.items[1].shape);
    ASSERT_EQ(c.points.size(), 2u);
    EXPECT_DOUBLE_EQ(c.points[1].opacity, 1.0);
    EXPECT_DOUBLE_EQ(c.shading.exponent, 20);
    const auto& t = std::get<TriangleItem>(tf.items[2].shape);
    EXPECT_FALSE(tf.items[2].enabled);
    EXPECT_TRUE(t.ramp);
    EXPECT_DOUBLE_EQ(t.half_width, 0.05);
    EXPECT_DOUBLE_EQ(t.opacity, 0.8);
}

TEST(ClassifyXml, RoundTripIsLossless) {
    std::mt19937_64 rng(7);
    std::uniform_real_distribution<double> u(0, 1);
    for (int trial = 0; trial < 20; ++trial) {
        TransferFunction tf;
        for (int i = 0; i < 6; ++i) {
            TfItem it;
            it.description = "item <" + std::to_string(i) + "> & \"q\"";
            it.enabled = (i % 3) != 0;
            const double a = u(rng), z = a + u(rng) * (1 - a);
            if (i % 3 == 0) {
                BoxItem b;
                b.density = {a, z};
                b.gradient = {a / 3, z};
                b.emissive = {float(u(rng)), float(u(rng)), float(u(rng))};
                b.diffuse = {float(u(rng)), 0.1f, 1.0f / 3.0f};
                b.glossiness = 1 + 100 * u(rng);
                b.absorptivity = u(rng) * 7;
                it.shape = b;
            } else if (i % 3 == 1) {
                CurveItem c;
                c.points = {{a, {0.1f, 0.2f, float(u(rng))}, u(rng)}, {z, {1, 1, 1}, u(rng)}};
                c.shading = {u(rng), u(rng), u(rng), 1 + u(rng) * 50};
                it.shape = c;
            } else {
                TriangleItem t;
                t.density = a;
                t.half_width = u(rng) / 10;
                t.gradient_min = a / 4;
                t.gradient_max = 0.5 + u(rng) / 2;
                t.ramp = trial % 2;
                t.color = {float(u(rng)), float(u(rng)), float(u(rng))};
                t.opacity = u(rng);
                it.shape = t;
            }
            tf.items.push_back(it);
        }
        const std::string xml = transfer_function_to_xml(tf);
        const TransferFunction back = parse_transfer_function(xml, "round.xml");
        EXPECT_TRUE(back == tf) << xml;
    }
}

TEST(ClassifyXml, SaveIsAtomicAndLoads) {
    test::TempDir dir;
    const std::string path = dir.file("tf.xml");
    const TransferFunction tf = parse_transfer_function(kExample, "example.xml");
    save_transfer_function(tf, path);
    EXPECT_TRUE(load_transfer_function(path) == tf);
    // Saving again replaces the file; no temporary files stay behind.
    save_transfer_function(tf, path);
    EXPECT_EQ(std::system(("test $(ls '" + dir.path() + "' | wc -l) -eq 1").c_str()), 0);
}

struct BadCase {
    const char* name;
    const char* xml;
    const char* expect_field;    // "line N, <element>"
    const char* expect_message;  // part of the message
};

static const BadCase kBad[] = {
    {"attribute twice",
     "<vvis-transfer-function version=\"1\">\n<box>\n<density min=\"0\" max=\"1\" "
     "max=\"0.5\"/>\n</box>\n</vvis-transfer-function>",
     "line 3, <density>", "'max' given twice"},
    {"second root",
     "<vvis-transfer-function version=\"1\"/>\n<vvis-transfer-function version=\"1\"/>",
     "line 2", "a second root element"},
    {"unknown element",
     "<vvis-transfer-function version=\"1\">\n<blob/>\n</vvis-transfer-function>", "line 2, <blob>",
     "unknown element"},
    {"unknown child",
     "<vvis-transfer-function version=\"1\">\n<box>\n<density min=\"0\" max=\"1\"/>\n"
     "<colour r=\"1\" g=\"1\" b=\"1\"/>\n</box>\n</vvis-transfer-function>",
     "line 4, <colour>", "unknown element"},
    {"missing attribute",
     "<vvis-transfer-function version=\"1\">\n<box>\n<density min=\"0\"/>\n"
     "</box>\n</vvis-transfer-function>",
     "line 3, <density>", "missing attribute 'max'"},
    {"min above max",
     "<vvis-transfer-function version=\"1\">\n<box>\n<density min=\"0.6\" max=\"0.2\"/>\n"
     "</box>\n</vvis-transfer-function>",
     "line 3, <density>", "min must not exceed max"},
    {"negative absorptivity",
     "<vvis-transfer-function version=\"1\">\n<box>\n"
     "<density min=\"0\" max=\"1\"/>\n<absorptivity "
     "value=\"-1\"/>\n</box>\n</vvis-transfer-function>",
     "line 4, <absorptivity>", "absorptivity must be >= 0"},
    {"opacity above one",
     "<vvis-transfer-function version=\"1\">\n<curve>\n"
     "<point density=\"0.5\" r=\"1\" g=\"1\" b=\"1\" "
     "opacity=\"1.5\"/>\n</curve>\n</vvis-transfer-function>",
     "line 3, <point>", "must lie in [0, 1]"},
    {"NaN",
     "<vvis-transfer-function version=\"1\">\n<box>\n<density min=\"nan\" max=\"1\"/>\n"
     "</box>\n</vvis-transfer-function>",
     "line 3, <density>", "finite number"},
    {"unknown version", "<vvis-transfer-function version=\"7\">\n</vvis-transfer-function>",
     "line 1, <vvis-transfer-function>", "unknown version '7'"},
    {"missing version", "<vvis-transfer-function>\n</vvis-transfer-function>",
     "line 1, <vvis-transfer-function>", "missing attribute 'version'"},
    {"wrong root", "<transfer version=\"1\"/>", "line 1, <transfer>", "root element"},
    {"not XML", "<vvis-transfer-function version=\"1\">\n<box>\n</vvis-transfer-function>",
     "line 3", "XML does not parse"},
    {"unknown attribute",
     "<vvis-transfer-function version=\"1\">\n<box colour=\"red\">\n"
     "<density min=\"0\" max=\"1\"/>\n</box>\n</vvis-transfer-function>",
     "line 2, <box>", "unknown attribute 'colour'"},
    {"unsorted points",
     "<vvis-transfer-function version=\"1\">\n<curve>\n"
     "<point density=\"0.5\" r=\"1\" g=\"1\" b=\"1\" opacity=\"0.5\"/>\n"
     "<point density=\"0.2\" r=\"1\" g=\"1\" b=\"1\" "
     "opacity=\"0.5\"/>\n</curve>\n</vvis-transfer-function>",
     "line 4, <point>", "sorted"},
    {"bad boolean",
     "<vvis-transfer-function version=\"1\">\n<box enabled=\"yes\">\n"
     "<density min=\"0\" max=\"1\"/>\n</box>\n</vvis-transfer-function>",
     "line 2, <box>", "true or false"},
    {"empty curve",
     "<vvis-transfer-function version=\"1\">\n<curve>\n</curve>\n</vvis-transfer-function>",
     "line 2, <curve>", "at least one"},
};

TEST(ClassifyXml, MalformedFilesNameLineAndElement) {
    for (const BadCase& c : kBad) {
        try {
            parse_transfer_function(c.xml, "bad.xml");
            ADD_FAILURE() << c.name << ": accepted";
        } catch (const InputError& e) {
            const std::string what = e.what();
            EXPECT_EQ(e.file(), "bad.xml") << c.name;
            EXPECT_NE(what.find(c.expect_field), std::string::npos) << c.name << ": " << what;
            EXPECT_NE(what.find(c.expect_message), std::string::npos) << c.name << ": " << what;
        }
    }
}

}  // namespace vvis
