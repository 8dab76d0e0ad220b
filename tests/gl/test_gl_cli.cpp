// The GL back ends from the command line: vvis render --backend, GL renderers by name,
// screenshots, vvis budget.
#include <cstdlib>
#include <string>
#include <vector>

#include "core/generators.h"
#include "core/volume_io.h"
#include "gl_test_util.h"
#include "test_util.h"

namespace vvis::test {
namespace {

std::string q(const std::string& s) {
    return "'" + s + "'";
}
const std::string kSample = q(std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat");

// A CPU renderer through GL (uploaded, drawn, read back) writes the same 8-bit image.
TEST(GlCli, CpuRenderersThroughEveryBackendWriteTheSameImage) {
    TempDir dir;
    const std::string common = " --renderer raycast-1 --size 48x40 --azimuth 30";
    ASSERT_EQ(run_vvis("render " + kSample + common + " -o " + q(dir.file("cpu.png"))).status, 0);
    for (const std::string b : {"egl", "egl-surfaceless", "osmesa"}) {
        SCOPED_TRACE(b);
        const RunResult r = run_vvis("render " + kSample + common + " --backend " + b + " -o " +
                                     q(dir.file(b + ".png")));
        ASSERT_EQ(r.status, 0) << r.output;
        const Image a = read_image(dir.file("cpu.png")), c = read_image(dir.file(b + ".png"));
        EXPECT_EQ(compare_images(a, c).max_abs, 0.0);
    }
}

TEST(GlCli, GlRenderersRenderByNameAndSaveTiffScreenshots) {
    TempDir dir;
    for (const std::string name : {"texture", "texture-preint"}) {
        SCOPED_TRACE(name);
        const RunResult r =
            run_vvis("render " + kSample + " --renderer " + name + " --size 40x40 --bits 16 -o " +
                     q(dir.file(name + ".tif")) + " --stats " + q(dir.file(name + ".json")));
        ASSERT_EQ(r.status, 0) << r.output;
        const Image im = read_image(dir.file(name + ".tif"));
        EXPECT_EQ(im.width, 40);
        double alpha = 0;
        for (size_t i = 3; i < im.rgba.size(); i += 4) alpha += im.rgba[i];
        EXPECT_GT(alpha, 1.0);
    }
    // Two stacks, a float format, the gradient-aware mode.
    for (const std::string extra :
         {"--renderer texture --stacks 2 --texture-format rgba16f",
          "--renderer texture-preint --gradient-aware --slices 64 --texture-size 64"}) {
        const RunResult r = run_vvis("render " + kSample + " " + extra + " --size 32x32 -o " +
                                     q(dir.file("x.png")));
        EXPECT_EQ(r.status, 0) << extra << "\n" << r.output;
    }
}

TEST(GlCli, BadBackendsAndTextureSettingsAreInputErrors) {
    TempDir dir;
    const std::string out = " -o " + q(dir.file("x.png")) + " --size 16x16";
    RunResult r = run_vvis("render " + kSample + " --renderer texture --backend cpu" + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("GL"), std::string::npos) << r.output;
    r = run_vvis("render " + kSample + " --backend vulkan" + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("osmesa"), std::string::npos) << r.output;
    r = run_vvis("render " + kSample + " --renderer texture --slices 100" + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("slices"), std::string::npos) << r.output;
    r = run_vvis("render " + kSample + " --renderer texture --texture-format rgb5" + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("texture-format"), std::string::npos) << r.output;
    // A stack that cannot fit in memory is refused before anything is allocated (this took
    // all memory and hours before).
    r = run_vvis("render " + kSample + " --renderer texture --texture-size 16384" + out);
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("lower --texture-size or --slices"), std::string::npos) << r.output;
    r = run_vvis("render " + kSample + " --renderer texture --backend egl-device --device 99" +
                 out);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_EQ(run_vvis("render " + kSample + " --renderer texture --device -1" + out).status, 2);
    r = run_vvis("budget " + kSample + " --budget 1 --backend bogus --size 16x16");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--backend"), std::string::npos) << r.output;
    EXPECT_EQ(run_vvis("budget " + kSample + " --budget 1e30").status, 2);
}

// The numbers of `key` in a stats JSON, in order (one per frame for the frames' keys).
std::vector<double> json_numbers(const std::string& json, const std::string& key) {
    std::vector<double> v;
    const std::string k = "\"" + key + "\": ";
    for (size_t at = json.find(k); at != std::string::npos; at = json.find(k, at + 1))
        v.push_back(std::strtod(json.c_str() + at + k.size(), nullptr));
    return v;
}

// What the GPU check (scripts/gpu-run) reads: the GL that drew, named in the output and the
// JSON; per frame the read-back time (within rays_ms) and the texture bytes built, so that
// frames that build a stack can be told apart from those that only draw.
TEST(GlCli, StatsNameTheGlAndSeparateReadbackAndBuilds) {
    TempDir dir;
    const std::string json = dir.file("t.json");
    // Azimuths 0 and 180 use the same (z) stack: built once at tolerance 0.
    const RunResult r = run_vvis("render " + kSample +
                                 " --renderer texture --reclassify 0 --size 32x32 --turntable 2"
                                 " --backend egl-surfaceless -o " +
                                 q(dir.file("t.png")) + " --stats " + q(json));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("GL "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("(egl-surfaceless)"), std::string::npos) << r.output;
    const std::string text = read_text(json);
    EXPECT_NE(text.find("\"gl\": \"GL "), std::string::npos) << text;
    const std::vector<double> readback = json_numbers(text, "readback_ms"),
                              rays = json_numbers(text, "rays_ms"),
                              built = json_numbers(text, "texture_bytes_built");
    ASSERT_EQ(readback.size(), 2u) << text;
    ASSERT_EQ(rays.size(), 2u);
    ASSERT_EQ(built.size(), 2u);
    for (int i = 0; i < 2; ++i) {
        EXPECT_GE(readback[size_t(i)], 0.0);
        EXPECT_LE(readback[size_t(i)], rays[size_t(i)]);
    }
    EXPECT_GT(built[0], 0.0);
    EXPECT_EQ(built[1], 0.0);
    // CPU renderers on the CPU name no GL and read nothing back.
    ASSERT_EQ(run_vvis("render " + kSample + " --renderer mip --size 16x16 -o " +
                       q(dir.file("m.png")) + " --stats " + q(dir.file("m.json")))
                  .status,
              0);
    const std::string cpu = read_text(dir.file("m.json"));
    EXPECT_EQ(cpu.find("\"gl\""), std::string::npos) << cpu;
    EXPECT_EQ(json_numbers(cpu, "readback_ms"), std::vector<double>{0.0});
}

TEST(GlCli, BudgetPrintsThePlansAndPicksOneWithinTheBudget) {
    TempDir dir;
    write_volume(make_marschner_lobb(24), dir.file("ml.nrrd"));
    const RunResult r =
        run_vvis("budget " + q(dir.file("ml.nrrd")) +
                 " --budget 0.5 --views 1 --size 24x24 --csv " + q(dir.file("plans.csv")));
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("best within 0.5 MiB"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("MAX_TEXTURE_SIZE"), std::string::npos) << r.output;
    const std::string csv = [&] {
        std::vector<uint8_t> b = read_binary(dir.file("plans.csv"));
        return std::string(b.begin(), b.end());
    }();
    // 32 slices of 32 x 32 RGBA8: 128 KiB, within budget and rendered.
    EXPECT_NE(csv.find("rgba8,32,32,1,131072,1,1,,texture,"), std::string::npos) << csv;
    EXPECT_EQ(run_vvis("budget " + q(dir.file("ml.nrrd")) + " --budget 0").status, 2);
}

}  // namespace
}  // namespace vvis::test
