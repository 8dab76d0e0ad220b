// vvis render / compare / bench end to end: files written, the stats JSON, turntables,
// preview, and the errors for bad options.
#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

#include "core/image.h"
#include "core/metrics.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::read_text;
using test::run_vvis;
using test::TempDir;

std::string q(const std::string& s) {
    return "'" + s + "'";
}
const std::string kSample = "'" + std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat'";

TEST(CliRender, RendersAnImageAndStats) {
    TempDir dir;
    const test::RunResult r =
        run_vvis("render " + kSample + " -o " + q(dir.file("a.png")) +
                 " --renderer raycast-1 --size 40x30 --stats " + q(dir.file("s.json")));
    ASSERT_EQ(r.status, 0) << r.output;
    const Image img = read_image(dir.file("a.png"));
    EXPECT_EQ(img.width, 40);
    EXPECT_EQ(img.height, 30);
    double alpha = 0;
    for (size_t i = 3; i < img.rgba.size(); i += 4) alpha += img.rgba[i];
    EXPECT_GT(alpha, 1.0) << "the head must show";
    const std::string json = read_text(dir.file("s.json"));
    for (const char* key : {"\"renderer\": \"raycast-1\"", "\"setup_ms\"", "\"frames\"",
                            "\"azimuth\"", "\"ms\"", "\"samples\"", "\"bricks_skipped\"",
                            "\"rays_terminated\"", "\"width\": 40", "\"height\": 30"})
        EXPECT_NE(json.find(key), std::string::npos) << key << "\n" << json;
}

// Emission without absorption has alpha 0: a straight-alpha PNG cannot hold it. The default
// file says so on stderr; --opaque writes it over black, as the viewer shows it.
TEST(CliRender, GlowWithoutAbsorptionIsWarnedAboutOrWrittenOpaque) {
    TempDir dir;
    test::write_text(dir.file("glow.xml"),
                     "<vvis-transfer-function version=\"1\"><box description=\"glow\">"
                     "<density min=\"0.2\" max=\"1\"/><emissive r=\"0.2\" g=\"0.1\" "
                     "b=\"0.05\"/><absorptivity value=\"0\"/></box></vvis-transfer-function>");
    const std::string args = "render " + kSample + " --tf " + q(dir.file("glow.xml")) +
                             " --renderer raycast-1 --size 32x32 -o ";
    const test::RunResult plain = run_vvis(args + q(dir.file("plain.png")));
    ASSERT_EQ(plain.status, 0) << plain.output;
    EXPECT_NE(plain.output.find("glow brighter than their opacity"), std::string::npos)
        << plain.output;
    const test::RunResult opaque = run_vvis(args + q(dir.file("opaque.png")) + " --opaque");
    ASSERT_EQ(opaque.status, 0) << opaque.output;
    EXPECT_EQ(opaque.output.find("warning"), std::string::npos) << opaque.output;
    double plain_light = 0, opaque_light = 0;
    const Image a = read_image(dir.file("plain.png")), b = read_image(dir.file("opaque.png"));
    for (size_t i = 0; i < a.rgba.size(); i += 4) plain_light += a.rgba[i];
    for (size_t i = 0; i < b.rgba.size(); i += 4) {
        opaque_light += b.rgba[i];
        EXPECT_EQ(b.rgba[i + 3], 1.0f);
    }
    EXPECT_EQ(plain_light, 0.0);  // alpha 0 everywhere: the straight file holds no light
    EXPECT_GT(opaque_light, 10.0);
}

TEST(CliRender, SettingsARendererCannotHonourAreWarnedAbout) {
    TempDir dir;
    test::write_text(dir.file("edges.xml"),
                     "<vvis-transfer-function version=\"1\"><box description=\"edges\">"
                     "<density min=\"0.1\" max=\"1\"/><gradient min=\"0.3\" max=\"1\"/>"
                     "<diffuse r=\"0.9\" g=\"0.6\" b=\"0.5\"/><absorptivity value=\"0.5\"/>"
                     "</box></vvis-transfer-function>");
    const std::string base = "render " + kSample + " --size 16x16 -o " + q(dir.file("a.png"));
    const test::RunResult preint =
        run_vvis(base + " --renderer raycast-preint --tf " + q(dir.file("edges.xml")));
    ASSERT_EQ(preint.status, 0) << preint.output;
    EXPECT_NE(preint.output.find("ignores the transfer function's gradient ranges"),
              std::string::npos)
        << preint.output;
    const test::RunResult segment =
        run_vvis(base + " --renderer raycast-2 --tf " + q(dir.file("edges.xml")));
    ASSERT_EQ(segment.status, 0) << segment.output;
    EXPECT_EQ(segment.output.find("gradient ranges"), std::string::npos) << segment.output;
    const test::RunResult fov = run_vvis(base + " --renderer raycast-1 --fov 10");
    ASSERT_EQ(fov.status, 0) << fov.output;
    EXPECT_NE(fov.output.find("ignores --fov"), std::string::npos) << fov.output;
}

TEST(CliRender, TurntableWritesNumberedFrames) {
    TempDir dir;
    const test::RunResult r = run_vvis(
        "render " + kSample + " -o " + q(dir.file("t.png")) +
        " --renderer mip --size 16x16 --turntable 4 --azimuth 10 --stats " + q(dir.file("t.json")));
    ASSERT_EQ(r.status, 0) << r.output;
    for (const char* f : {"t-000.png", "t-001.png", "t-002.png", "t-003.png"})
        EXPECT_EQ(read_image(dir.file(f)).width, 16) << f;
    const std::string json = read_text(dir.file("t.json"));
    EXPECT_NE(json.find("\"azimuth\": 10,"), std::string::npos) << json;
    EXPECT_NE(json.find("\"azimuth\": 280,"), std::string::npos) << json;
}

TEST(CliRender, PreviewAndTiffOutput) {
    TempDir dir;
    ASSERT_EQ(run_vvis("render " + kSample + " -o " + q(dir.file("p.tif")) +
                       " --size 24x24 --preview --bits 16")
                  .status,
              0);
    EXPECT_EQ(read_image(dir.file("p.tif")).width, 24);
}

TEST(CliRender, CompareReportsIdenticalAndDifferentImages) {
    TempDir dir;
    ASSERT_EQ(
        run_vvis("render " + kSample + " -o " + q(dir.file("a.png")) + " --size 20x20").status, 0);
    ASSERT_EQ(
        run_vvis("render " + kSample + " -o " + q(dir.file("b.png")) + " --size 20x20 --azimuth 90")
            .status,
        0);
    const test::RunResult same =
        run_vvis("compare " + q(dir.file("a.png")) + " " + q(dir.file("a.png")));
    EXPECT_EQ(same.status, 0);
    EXPECT_NE(same.output.find("rmse 0"), std::string::npos) << same.output;
    const test::RunResult other =
        run_vvis("compare " + q(dir.file("a.png")) + " " + q(dir.file("b.png")));
    EXPECT_EQ(other.status, 0);
    EXPECT_EQ(other.output.find("rmse 0\n"), std::string::npos) << other.output;
}

TEST(CliRender, BadOptionsExitWith2) {
    TempDir dir;
    const std::string out = " -o " + q(dir.file("x.png"));
    const test::RunResult unknown = run_vvis("render " + kSample + out + " --renderer raycast-9");
    EXPECT_EQ(unknown.status, 2);
    EXPECT_NE(unknown.output.find("raycast-2"), std::string::npos) << "lists the known renderers\n"
                                                                   << unknown.output;
    EXPECT_EQ(run_vvis("render " + kSample + out + " --step 0").status, 2);
    EXPECT_EQ(run_vvis("render " + kSample + out + " --size 0x10").status, 2);
    // Sizes that wrapped around in a 32-bit int, and signs.
    for (const char* size : {"4294967360x64", "64x4294967312", "+64x64", "64x64x", "64 x64"}) {
        const test::RunResult r = run_vvis("render " + kSample + out + " --size '" + size + "'");
        EXPECT_EQ(r.status, 2) << size << "\n" << r.output;
        EXPECT_NE(r.output.find("--size"), std::string::npos) << r.output;
    }
    // Values that were clamped or read as "automatic" without a word.
    for (const char* bad :
         {"--renderer iso --isovalue -1e308", "--renderer iso --isovalue nan",
          "--renderer first-hit --threshold 1e308", "--turntable -3", "--threads -1"}) {
        const test::RunResult r = run_vvis("render " + kSample + out + " --size 8x8 " + bad);
        EXPECT_EQ(r.status, 2) << bad << "\n" << r.output;
    }
    // Spacing beyond what float positions resolve (rendered blank before).
    const test::RunResult tiny_spacing =
        run_vvis("render " + kSample + out + " --size 8x8 --spacing 1e-40,1e-40,1e-40");
    EXPECT_EQ(tiny_spacing.status, 2) << tiny_spacing.output;
    EXPECT_NE(tiny_spacing.output.find("1e-12"), std::string::npos) << tiny_spacing.output;
    // A step so small that a ray would take hours (or not move): the smallest one is named.
    const test::RunResult tiny = run_vvis("render " + kSample + out + " --size 8x8 --step 1e-12");
    EXPECT_EQ(tiny.status, 2) << tiny.output;
    EXPECT_NE(tiny.output.find("smallest step"), std::string::npos) << tiny.output;
    EXPECT_EQ(run_vvis("render " + kSample + out + " --interp sinc").status, 2);
    EXPECT_EQ(run_vvis("render " + kSample + " -o " + q(dir.file("x.jpg"))).status, 2);
    const test::RunResult gl = run_vvis("render " + kSample + out + " --backend directx");
    EXPECT_EQ(gl.status, 2);
    EXPECT_NE(gl.output.find("--backend"), std::string::npos) << gl.output;
    std::ifstream none(dir.file("x.png"));
    EXPECT_FALSE(none.good()) << "nothing is written for bad options";
}

// --min-opacity and --intermediate-scale reach the shear-warp: a threshold above the faint
// materials composites fewer samples, a finer intermediate image more; bad values exit 2.
TEST(CliRender, ShearWarpOptions) {
    TempDir dir;
    const auto samples = [&](const std::string& extra) {
        const std::string json = dir.file("sw.json");
        const test::RunResult r =
            run_vvis("render " + kSample + " -o " + q(dir.file("sw.png")) +
                     " --renderer shearwarp --size 48x48 --azimuth 30 --stats " + q(json) + extra);
        EXPECT_EQ(r.status, 0) << r.output;
        const std::string text = read_text(json);
        const size_t at = text.find("\"samples\": ");
        return at == std::string::npos ? -1LL : std::stoll(text.substr(at + 11));
    };
    const long long exact = samples(""), thresholded = samples(" --min-opacity 0.2"),
                    fine = samples(" --intermediate-scale 2");
    EXPECT_GT(exact, 0);
    EXPECT_LT(thresholded, exact);
    EXPECT_GT(fine, 2 * exact);
    const std::string out = " -o " + q(dir.file("bad.png")) + " --renderer shearwarp";
    const test::RunResult bad = run_vvis("render " + kSample + out + " --min-opacity 1.5");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.output.find("min-opacity"), std::string::npos) << bad.output;
    EXPECT_EQ(run_vvis("render " + kSample + out + " --intermediate-scale 9").status, 2);
    // Given to another renderer: rendered, with a warning that they do nothing there.
    const test::RunResult other = run_vvis("render " + kSample + " -o " + q(dir.file("mip.png")) +
                                           " --renderer mip --size 16x16 --min-opacity 0.1");
    EXPECT_EQ(other.status, 0) << other.output;
    EXPECT_NE(other.output.find("renderer mip ignores --min-opacity"), std::string::npos)
        << other.output;
    // And the settings shearwarp does not take.
    const test::RunResult sw =
        run_vvis("render " + kSample + " -o " + q(dir.file("sw.png")) +
                 " --renderer shearwarp --size 16x16 --step 0.5 --interp cubic --stacks 2");
    EXPECT_EQ(sw.status, 0) << sw.output;
    for (const char* w : {"ignores --step", "ignores --interp cubic", "ignores the texture"})
        EXPECT_NE(sw.output.find(w), std::string::npos) << w << "\n" << sw.output;
}

// --gradient reaches the scene: fourth-order normals change the lit sample a little; a bad
// name exits 2 and lists the filters.
TEST(CliRender, PreintegrationColourModes) {
    // vvis's mean-value colour (manual 6.2.1) against the attenuated one: both render, and
    // the attenuated one is the closer to the reference (sample, 96^2: 38.6 against 35.2 dB
    // at 128^2 when this was written).
    TempDir dir;
    const std::string base = "render " + kSample + " --size 96x96 -o ";
    ASSERT_EQ(run_vvis(base + q(dir.file("ref.png")) + " --renderer reference").status, 0);
    for (const char* c : {"attenuated", "mean"})
        ASSERT_EQ(run_vvis(base + q(dir.file(std::string(c) + ".png")) +
                           " --renderer raycast-preint --preint-color " + c)
                      .status,
                  0);
    const Image ref = read_image(dir.file("ref.png"));
    EXPECT_GT(psnr(read_image(dir.file("attenuated.png")), ref),
              psnr(read_image(dir.file("mean.png")), ref) + 1.0);
    EXPECT_EQ(run_vvis(base + q(dir.file("x.png")) +
                       " --renderer raycast-preint --preint-color "
                       "plain")
                  .status,
              2);
}

TEST(CliRender, GradientFilter) {
    TempDir dir;
    const std::string base = "render " + kSample + " --renderer raycast-1 --size 48x48 -o ";
    ASSERT_EQ(run_vvis(base + q(dir.file("c.png"))).status, 0);
    const test::RunResult four = run_vvis(base + q(dir.file("f.png")) + " --gradient fourth-order");
    ASSERT_EQ(four.status, 0) << four.output;
    const double d = psnr(read_image(dir.file("c.png")), read_image(dir.file("f.png")));
    EXPECT_LT(d, 60) << "other normals, other shading";
    EXPECT_GT(d, 25) << "the same head";
    const test::RunResult bad = run_vvis(base + q(dir.file("b.png")) + " --gradient sobel");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.output.find("--gradient"), std::string::npos) << bad.output;
    EXPECT_NE(bad.output.find("fourth-order"), std::string::npos) << bad.output;
}

TEST(CliRender, BenchWritesTheTable) {
    TempDir dir;
    const test::RunResult r =
        run_vvis("bench " + kSample + " --out " + q(dir.path()) +
                 " --size 24x24 --runs 1 --renderers raycast-1,raycast-2,mip");
    ASSERT_EQ(r.status, 0) << r.output;
    const std::string md = read_text(dir.file("renderers.md"));
    EXPECT_NE(md.find("| raycast-2 |"), std::string::npos) << md;
    EXPECT_NE(md.find("| mip |"), std::string::npos) << md;
    EXPECT_EQ(read_image(dir.file("reference.png")).width, 24);
}

}  // namespace
}  // namespace vvis
