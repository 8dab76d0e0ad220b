// The desktop viewer, driven by `vvis view --script` under a display (scripts/test runs the
// suite under xvfb-run; without a display these tests skip), and its preferences file.
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdlib>
#include <fstream>
#include <map>
#include <variant>

#include "app/preferences.h"
#include "classify/tf_xml.h"
#include "gl_test_util.h"
#include "test_util.h"

namespace vvis::test {
namespace {

std::string q(const std::string& s) {
    return "'" + s + "'";
}
const std::string kSample = q(std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat");

bool have_display() {
    const char* d = std::getenv("DISPLAY");
    return d && *d;
}

// Fast preferences for llvmpipe: small textures and previews.
std::string fast_prefs(const TempDir& dir) {
    const std::string path = dir.file("prefs.conf");
    write_text(path,
               "texture_size_exponent = 6\nslices_exponent = 6\npreview_size = 64\nstep = 1\n");
    return path;
}

RunResult run_script(const TempDir& dir, const std::string& script, int w = 320, int h = 240,
                     const std::string& prefs = "") {
    write_text(dir.file("script.txt"), script);
    return run_vvis("view " + kSample + " --hidden --script " + q(dir.file("script.txt")) +
                    " --prefs " + q(prefs.empty() ? fast_prefs(dir) : prefs) + " --width " +
                    std::to_string(w) + " --height " + std::to_string(h));
}

double alpha_sum(const Image& im) {
    double a = 0;
    for (size_t i = 3; i < im.rgba.size(); i += 4) a += im.rgba[i];
    return a;
}

TEST(Viewer, ScriptedSessionRotatesZoomsEditsTheTfAndScalesBrightness) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    const std::string script =
        "wait\nscreenshot " + f("start.png") + "\ndrag left 100 120 180 120\nwait\nscreenshot " +
        f("rotated.png") + "\nwheel 1\nwait\nscreenshot " + f("zoomed.png") +
        "\nbrightness 64\nwait\nscreenshot " + f("dim.png") + "\nbrightness 96\nwait\nscreenshot " +
        f("brighter.png") + "\ntf-editor show\ntf-element 0.0 0.3 1.0 1.0\nwait\nscreenshot " +
        f("tf.png") + "\ntf-save " + f("tf.xml") + "\ntf-open " + f("tf.xml") +
        "\nwait\nscreenshot " + f("reopened.png") + "\nwindow-screenshot " + f("window.png") +
        "\nquit\n";
    const RunResult r = run_script(dir, script);
    ASSERT_EQ(r.status, 0) << r.output;
    const Image start = read_image(f("start.png")), rotated = read_image(f("rotated.png"));
    EXPECT_EQ(start.width, 320);
    EXPECT_EQ(start.height, 240);
    EXPECT_GT(alpha_sum(start), 500) << "the head must show";
    EXPECT_LT(psnr(start, rotated), 30) << "rotating changes the image";
    EXPECT_GT(alpha_sum(read_image(f("zoomed.png"))), 1.1 * alpha_sum(rotated))
        << "zooming in covers more pixels";
    // Brightness scales colour by brightness / 128 (no pixel of the dim image saturates).
    const Image dim = read_image(f("dim.png")), brighter = read_image(f("brighter.png"));
    double sd = 0, sb = 0;
    for (size_t i = 0; i < dim.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) sd += dim.rgba[i + c], sb += brighter.rgba[i + c];
    EXPECT_NEAR(sb / sd, 96.0 / 64.0, 0.02);
    EXPECT_LT(psnr(brighter, read_image(f("tf.png"))), 30) << "the new element shows";
    const TransferFunction tf = load_transfer_function(f("tf.xml"));
    ASSERT_FALSE(tf.items.empty());
    EXPECT_EQ(tf.items.front().description, "element " + std::to_string(tf.items.size()));
    EXPECT_GT(psnr(read_image(f("tf.png")), read_image(f("reopened.png"))), 60)
        << "the reopened TF renders the same";
    EXPECT_EQ(read_image(f("window.png")).width, 320);
}

TEST(Viewer, SwitchesThroughEveryRenderer) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    register_cpu_renderers();
    gl::register_gl_renderers();
    TempDir dir;
    std::string script;
    std::vector<std::string> names;
    for (const std::string& n : renderer_names()) {
        if (n == "reference") continue;  // not in the viewer's menu: seconds per frame
        names.push_back(n);
        script += "renderer " + n + "\nwait\nscreenshot " + dir.file(n + ".png") + "\n";
    }
    const RunResult r = run_script(dir, script + "quit\n", 160, 120);
    ASSERT_EQ(r.status, 0) << r.output;
    for (const std::string& n : names)
        EXPECT_GT(alpha_sum(read_image(dir.file(n + ".png"))), 50) << n;
}

TEST(Viewer, OpensInTheBackgroundAndReadsRawFilesWithTheirLayout) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    // The sample as a headerless file: `vvis view` takes --raw as the other commands do.
    ASSERT_EQ(run_vvis("convert " + kSample + " -o " + q(f("head.raw"))).status, 0);
    write_text(f("s1.txt"), "renderer raycast-1\nwait\nscreenshot " + f("raw.png") + "\nquit\n");
    const RunResult raw =
        run_vvis("view " + q(f("head.raw")) + " --raw 128x128x84:uint8 --hidden --script " +
                 q(f("s1.txt")) + " --prefs " + q(fast_prefs(dir)) + " --width 160 --height 120");
    ASSERT_EQ(raw.status, 0) << raw.output;
    // File > Open's path: on a thread; an error keeps the old volume, another volume shows
    // once it is ready, and the sample again gives the first image.
    const RunResult r = run_script(
        dir,
        "renderer raycast-1\nwait\nscreenshot " + f("a.png") + "\nopen-background " +
            f("missing.nrrd") + "\nwait\nexpect-error\nscreenshot " + f("still.png") +
            "\nopen-background " + test::shared_data("nut.nhdr") + "\nwait\nscreenshot " +
            f("nut.png") + "\nopen-background " + kSample.substr(1, kSample.size() - 2) +
            "\nwait\nscreenshot " + f("b.png") + "\nquit\n",
        160, 120);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_GT(psnr(read_image(f("a.png")), read_image(f("still.png"))), 60);
    EXPECT_LT(psnr(read_image(f("a.png")), read_image(f("nut.png"))), 30) << "another volume";
    EXPECT_GT(psnr(read_image(f("a.png")), read_image(f("b.png"))), 60) << "the same head again";
    EXPECT_GT(psnr(read_image(f("raw.png")), read_image(f("a.png"))), 60)
        << "the raw file with its layout is the same volume";
}

TEST(Viewer, AFixedRenderSizeKeepsItsAspectRatio) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    write_text(dir.file("square.conf"),
               "texture_size_exponent = 6\nslices_exponent = 6\n"
               "preview_size = 64\nstep = 1\nimage_width = 120\n"
               "image_height = 120\n");
    const RunResult r = run_script(
        dir,
        "renderer raycast-1\nwheel 15\nwait\nwindow-screenshot " + dir.file("w.png") + "\nquit\n",
        320, 240, dir.file("square.conf"));
    ASSERT_EQ(r.status, 0) << r.output;
    const Image w = read_image(dir.file("w.png"));
    ASSERT_EQ(w.width, 320);
    // A square image in a 320 x 240 window: 240 x 240 in the middle, black bars of 40
    // columns on each side (below the menu bar). Zoomed in, the head fills the image, so a
    // stretched image would cover the bars. Zoomed in, the head fills the image, so a
    // stretched image would cover the bars.
    double bars = 0, middle = 0;
    for (int y = 40; y < 230; ++y)
        for (int x = 0; x < 320; ++x) {
            const float* p = w.pixel(x, y);
            const double v = p[0] + p[1] + p[2];
            (x < 38 || x >= 282 ? bars : middle) += v;
        }
    EXPECT_EQ(bars, 0.0) << "nothing is drawn in the bars";
    EXPECT_GT(middle, 100.0) << "the head is drawn in the middle";
}

TEST(Viewer, BadFilesShowAnErrorAndKeepThePreviousVolume) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    TempDir dir;
    write_text(dir.file("bad.xml"), "<vvis-transfer-function version=\"1\"><box/>");
    const std::string script = "open " + dir.file("missing.nrrd") + "\nexpect-error\ntf-open " +
                               dir.file("bad.xml") + "\nexpect-error\nwait\nscreenshot " +
                               dir.file("still.png") + "\nquit\n";
    const RunResult r = run_script(dir, script, 160, 120);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_GT(alpha_sum(read_image(dir.file("still.png"))), 50);
}

// Saving the TF (or a screenshot) onto the open volume's own files is refused, as on the
// command line; the volume stays as it was.
TEST(Viewer, SavesNeverReplaceTheOpenVolume) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    TempDir dir;
    const std::string sample = std::string(VVIS_SOURCE_DIR) + "/data/brainsmall.dat";
    const std::string copy = dir.file("head.dat");
    ASSERT_EQ(std::system(("cp '" + sample + "' '" + copy + "' && cp '" + VVIS_SOURCE_DIR +
                           "/data/brainsmall.raw' '" + dir.file("brainsmall.raw") + "'")
                              .c_str()),
              0);
    const std::string before = read_text(copy);
    const std::string script = "open " + copy + "\nwait\ntf-save " + copy +
                               "\nexpect-error\ntf-save " + dir.file("brainsmall.raw") +
                               "\nexpect-error\nquit\n";
    const RunResult r = run_script(dir, script, 160, 120);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(read_text(copy), before);
    EXPECT_GT(read_binary(dir.file("brainsmall.raw")).size(), 1000u);
}

TEST(Viewer, ABadScriptValueNamesItsLine) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    TempDir dir;
    const RunResult r = run_script(dir, "wait\nbrightness 12x\nquit\n", 160, 120);
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("line 2: brightness: expected an integer"), std::string::npos)
        << r.output;
}

TEST(Viewer, ThousandRandomEventsDoNotCrashIt) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    TempDir dir;
    const RunResult r = run_script(dir, "random 1000 12345\nwait\nquit\n", 200, 150);
    EXPECT_EQ(r.status, 0) << r.output;
}

TEST(Viewer, ACorruptPreferencesFileGivesAWarningNotAFailure) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY";
    TempDir dir;
    write_text(dir.file("corrupt.conf"),
               std::string("brightness = lots\n\xff\xfe\x00garbage\n", 30));
    const RunResult r = run_script(dir, "wait\nscreenshot " + dir.file("ok.png") + "\nquit\n", 160,
                                   120, dir.file("corrupt.conf"));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("corrupt.conf"), std::string::npos) << r.output;
}

TEST(Viewer, GradientFilterPreferenceRecomputesTheGradients) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    const RunResult r = run_script(
        dir, "renderer raycast-1\nwait\nscreenshot " + f("central.png") +
                 "\ngradient-filter fourth-order\nwait\nscreenshot " + f("fourth.png") +
                 "\ngradient-filter central\nwait\nscreenshot " + f("back.png") + "\nquit\n");
    ASSERT_EQ(r.status, 0) << r.output;
    const Image central = read_image(f("central.png")), fourth = read_image(f("fourth.png"));
    EXPECT_GT(alpha_sum(central), 500) << "the head must show";
    // The automatic TF is lit: other normals, another image, but the same head.
    const double changed = psnr(central, fourth);
    EXPECT_LT(changed, 60) << "the shading follows the new gradients";
    EXPECT_GT(changed, 25);
    EXPECT_GT(psnr(central, read_image(f("back.png"))), 60) << "central again: the same image";
    const RunResult bad = run_script(dir, "gradient-filter sobel\nquit\n");
    EXPECT_NE(bad.status, 0);
    EXPECT_NE(bad.output.find("fourth-order"), std::string::npos) << bad.output;
}

TEST(Viewer, ANewElementIsCreatedOnOkOnlyAndFirstInTheList) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    // Manual 4.3.3: the material editor opens for the new element; "Cancel" does not create
    // it, "OK" does, on top (first fit); the render shows it only then.
    const RunResult r = run_script(
        dir, "renderer raycast-1\nwait\nscreenshot " + f("before.png") + "\ntf-save " +
                 f("before.xml") + "\ntf-editor show\ntf-element 0.0 0.3 1.0 1.0 pending\nwait\n" +
                 "screenshot " + f("pending.png") + "\ntf-save " + f("pending.xml") +
                 "\ntf-element 0.0 0.3 1.0 1.0 cancel\ntf-save " + f("cancelled.xml") +
                 "\ntf-element 0.0 0.3 1.0 1.0 ok\nwait\nscreenshot " + f("ok.png") + "\ntf-save " +
                 f("ok.xml") + "\nquit\n");
    ASSERT_EQ(r.status, 0) << r.output;
    const size_t n = load_transfer_function(f("before.xml")).items.size();
    EXPECT_EQ(load_transfer_function(f("pending.xml")).items.size(), n);
    EXPECT_EQ(load_transfer_function(f("cancelled.xml")).items.size(), n);
    const TransferFunction ok = load_transfer_function(f("ok.xml"));
    ASSERT_EQ(ok.items.size(), n + 1);
    const BoxItem* b = std::get_if<BoxItem>(&ok.items.front().shape);
    ASSERT_NE(b, nullptr) << "the new element is first";
    EXPECT_NEAR(b->density.min, 0.3, 1e-9);
    EXPECT_NEAR(b->gradient.max, 1.0, 1e-9);
    EXPECT_GT(psnr(read_image(f("before.png")), read_image(f("pending.png"))), 60)
        << "a pending element does not render";
    EXPECT_LT(psnr(read_image(f("before.png")), read_image(f("ok.png"))), 30);
    const RunResult bad = run_script(dir, "tf-element 0 0 1 1 maybe\nquit\n");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.output.find("expected ok, cancel or pending"), std::string::npos) << bad.output;
}

TEST(Viewer, ScreenshotsAreOpaqueAsShownOrKeepTheirAlpha) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    const RunResult r = run_script(dir, "renderer raycast-1\nwait\nscreenshot " + f("alpha.png") +
                                            "\nscreenshot " + f("shown.png") + " opaque\nquit\n");
    ASSERT_EQ(r.status, 0) << r.output;
    const Image alpha = read_image(f("alpha.png")), shown = read_image(f("shown.png"));
    ASSERT_EQ(alpha.rgba.size(), shown.rgba.size());
    EXPECT_GT(alpha_sum(alpha), 500);
    EXPECT_LT(alpha_sum(alpha), 0.9 * double(alpha.pixel_count())) << "the background is clear";
    EXPECT_EQ(alpha_sum(shown), double(shown.pixel_count())) << "opaque everywhere";
    // Over black: the shown colour is the premultiplied colour. The file with alpha holds
    // straight colour, clamped to 1 where emission exceeds absorption (colour > alpha) and 0
    // where alpha is 0: those pixels are left out; the others agree within 8-bit rounding
    // on both sides (up to 1.5 levels).
    double worst = 0;
    size_t compared = 0;
    for (size_t i = 0; i < alpha.rgba.size(); i += 4) {
        const float a = alpha.rgba[i + 3];
        const float m = std::max({alpha.rgba[i], alpha.rgba[i + 1], alpha.rgba[i + 2]});
        if (!(a > 0) || m / a > 0.99f) continue;
        ++compared;
        for (int c = 0; c < 3; ++c)
            worst = std::max(worst, double(std::fabs(alpha.rgba[i + c] - shown.rgba[i + c])));
    }
    EXPECT_GT(compared, 200u);
    EXPECT_LT(worst, 2.0 / 255);
}

// "key value" lines of the script's stats command.
std::map<std::string, std::string> read_stats(const std::string& path) {
    std::map<std::string, std::string> m;
    std::ifstream f(path);
    std::string k, v;
    while (f >> k >> v) m[k] = v;
    return m;
}

TEST(Viewer, TextureStacksAreNotReclassifiedWhileDragging) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    // The automatic TF is lit, so a 30-degree turn moves the headlight past the 2 %
    // tolerance: the stacks are re-classified, but only once the mouse is released.
    const RunResult r =
        run_script(dir, "renderer texture\nwait\nstats " + f("start.txt") +
                            "\ndrag left 100 120 160 120 6\nstats " + f("dragging.txt") +
                            "\nwait\nstats " + f("released.txt") + "\nquit\n");
    ASSERT_EQ(r.status, 0) << r.output;
    auto start = read_stats(f("start.txt")), drag = read_stats(f("dragging.txt")),
         done = read_stats(f("released.txt"));
    EXPECT_EQ(start["renderer"], "texture");
    EXPECT_GT(std::stoll(start["texture_bytes_built"]), 0);
    EXPECT_EQ(drag["preview"], "1");
    EXPECT_EQ(drag["texture_bytes_built"], "0") << "no re-classification while dragging";
    EXPECT_EQ(done["preview"], "0");
    EXPECT_GT(std::stoll(done["texture_bytes_built"]), 0) << "re-classified on release";
}

TEST(Viewer, BrightnessScalesTheShownImageWithoutANewFrame) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    const RunResult r = run_script(dir, "renderer raycast-2\nwait\nstats " + f("a.txt") +
                                            "\nscreenshot " + f("a.png") +
                                            "\nkey minus\nkey "
                                            "minus\nwait\nstats " +
                                            f("b.txt") + "\nscreenshot " + f("b.png") + "\nquit\n");
    ASSERT_EQ(r.status, 0) << r.output;
    // The same frame (its statistics to the digit), shown at 108 / 128.
    EXPECT_EQ(read_stats(f("a.txt")), read_stats(f("b.txt")));
    const Image a = read_image(f("a.png")), b = read_image(f("b.png"));
    double sa = 0, sb = 0;
    for (size_t i = 0; i < a.rgba.size(); i += 4)
        for (int c = 0; c < 3; ++c) sa += a.rgba[i + c], sb += b.rgba[i + c];
    EXPECT_NEAR(sb / sa, 108.0 / 128.0, 0.02);
}

TEST(Viewer, YourTransferFunctionStaysWhenAnotherVolumeOpens) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    TransferFunction mine;
    TfItem item;
    BoxItem b;
    b.density = {0.25, 1.0};
    b.gradient = {0.0, 1.0};
    b.emissive = {0.3f, 0.1f, 0.05f};
    b.diffuse = {0.2f, 0.5f, 0.3f};
    b.absorptivity = 0.4;
    item.shape = b;
    mine.items.push_back(item);
    save_transfer_function(mine, f("mine.xml"));
    const std::string nut = test::shared_data("nut.nhdr");
    const std::string view =
        " --hidden --prefs " + q(fast_prefs(dir)) + " --width 160 --height 120";
    // The sample, then the user's TF, then another volume: it used to get the automatic
    // TF; now it keeps the user's, says so, and the editor's Automatic gives its own.
    const RunResult kept = run_script(
        dir,
        "tf-open " + f("mine.xml") + "\nopen-background " + nut + "\nwait\nscreenshot " +
            f("kept.png") + "\ntf-automatic\nwait\nscreenshot " + f("auto.png") + "\nquit\n",
        160, 120);
    ASSERT_EQ(kept.status, 0) << kept.output;
    EXPECT_NE(kept.output.find("kept your transfer function (" + f("mine.xml")), std::string::npos)
        << kept.output;
    // The same volume opened with that TF, and with its automatic one.
    write_text(f("direct.txt"), "wait\nscreenshot " + f("direct_mine.png") +
                                    "\ntf-automatic\nwait\nscreenshot " + f("direct_auto.png") +
                                    "\nquit\n");
    const RunResult direct = run_vvis("view " + q(nut) + " --tf " + q(f("mine.xml")) +
                                      " --script " + q(f("direct.txt")) + view);
    ASSERT_EQ(direct.status, 0) << direct.output;
    // A TF opened before any volume waits for one (it was dropped).
    write_text(f("early.txt"), "open " + nut + "\nwait\nscreenshot " + f("early.png") + "\nquit\n");
    const RunResult early =
        run_vvis("view --tf " + q(f("mine.xml")) + " --script " + q(f("early.txt")) + view);
    ASSERT_EQ(early.status, 0) << early.output;
    const Image mine_img = read_image(f("direct_mine.png"));
    EXPECT_GT(psnr(read_image(f("kept.png")), mine_img), 60);
    EXPECT_GT(psnr(read_image(f("early.png")), mine_img), 60);
    EXPECT_GT(psnr(read_image(f("auto.png")), read_image(f("direct_auto.png"))), 60);
    EXPECT_LT(psnr(read_image(f("auto.png")), mine_img), 40) << "the two TFs look different";
}

TEST(Viewer, ARendererErrorSettlesTheView) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    // Stacks far beyond the memory: the texture renderer refuses them. The view used to
    // wait for a frame that never came (`wait` timed out after 120 s, the loop spun).
    write_text(dir.file("big.conf"), "texture_size_exponent = 14\nslices_exponent = 14\n");
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = run_script(dir, "renderer texture\nwait\nexpect-error\nquit\n", 160, 120,
                                   dir.file("big.conf"));
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("texture-size"), std::string::npos) << r.output;
    EXPECT_LT(s, 30) << "seconds";
}

TEST(Viewer, AutomaticChosenWhileAVolumeOpensWinsOverAGradientFilterChange) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    const auto f = [&](const std::string& n) { return dir.file(n); };
    ASSERT_EQ(run_vvis("generate ml 96 -o " + q(f("ml.nhdr"))).status, 0);
    ASSERT_EQ(run_vvis("tf suggest " + q(f("ml.nhdr")) + " --write-tf " + q(f("auto.xml"))).status,
              0);
    ASSERT_EQ(run_vvis("tf suggest " + kSample + " --write-tf " + q(f("mine.xml"))).status, 0);
    // The user's TF, then a background open, then Automatic and another gradient filter
    // before it is done: the new volume must get its own automatic TF (the filter change
    // used to bring the user's TF back).
    const RunResult r =
        run_script(dir,
                   "tf-open " + f("mine.xml") + "\nopen-background " + f("ml.nhdr") +
                       "\ntf-automatic\ngradient-filter fourth-order\nwait\n"
                       "tf-save " +
                       f("out.xml") + "\nquit\n",
                   160, 120);
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_EQ(transfer_function_to_xml(load_transfer_function(f("out.xml"))),
              transfer_function_to_xml(load_transfer_function(f("auto.xml"))));
}

TEST(Viewer, AnEmptyViewerSettlesAndWaits) {
    if (!have_display()) GTEST_SKIP() << "no DISPLAY (scripts/test runs this under xvfb-run)";
    TempDir dir;
    // No volume: nothing to render is a settled view (it used to stay "dirty", so `wait`
    // timed out after 120 s and the main loop never waited for events: a busy core).
    write_text(dir.file("s.txt"), "wait\nquit\n");
    const auto t0 = std::chrono::steady_clock::now();
    const RunResult r = run_vvis("view --hidden --script " + q(dir.file("s.txt")) + " --prefs " +
                                 q(fast_prefs(dir)) + " --width 160 --height 120");
    const double s = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
    ASSERT_EQ(r.status, 0) << r.output;
    EXPECT_LT(s, 30) << "seconds";
}

TEST(Preferences, RoundTripAndDefaultsForBadLines) {
    TempDir dir;
    app::Preferences p;
    p.texture_size_exponent = 7;
    p.slices_exponent = 9;
    p.image_width = 640;
    p.image_height = 480;
    p.preview_size = 100;
    p.step = 0.5;
    p.brightness = 77;
    p.renderer = "shearwarp";
    p.shearwarp_min_opacity = 0.05;
    p.shearwarp_intermediate_scale = 2;
    p.gradient_filter = GradientFilter::FourthOrder;
    p.texture_stacks = 2;
    p.texture_format = "rgba16f";
    p.texture_reclassify = 0.1234567;
    p.preint_gradient_aware = true;
    app::save_preferences(p, dir.file("p.conf"));
    std::vector<std::string> warnings;
    const app::Preferences back = app::load_preferences(dir.file("p.conf"), &warnings);
    EXPECT_TRUE(warnings.empty());
    EXPECT_EQ(app::preferences_to_text(back), app::preferences_to_text(p));
    EXPECT_EQ(back.gradient_filter, GradientFilter::FourthOrder);
    EXPECT_EQ(back.texture_stacks, 2);
    EXPECT_EQ(back.texture_format, "rgba16f");
    EXPECT_EQ(back.texture_reclassify, 0.1234567);
    EXPECT_TRUE(back.preint_gradient_aware);
    EXPECT_EQ(back.stack_bytes(), 4LL * 128 * 128 * 512);

    write_text(dir.file("bad.conf"),
               "brightness = 999\nstep = nan\nnonsense\nfoo = 1\nslices_exponent = 5\n"
               "shearwarp_min_opacity = 2\nshearwarp_intermediate_scale = 9\n"
               "gradient_filter = sobel\ntexture_stacks = 3\ntexture_format = rgb8\n"
               "texture_reclassify = -1\npreint_gradient_aware = yes\n");
    warnings.clear();
    const app::Preferences bad = app::load_preferences(dir.file("bad.conf"), &warnings);
    EXPECT_EQ(warnings.size(), 11u);
    EXPECT_EQ(bad.gradient_filter, GradientFilter::Central);
    EXPECT_EQ(bad.shearwarp_min_opacity, 0.0);
    EXPECT_EQ(bad.shearwarp_intermediate_scale, 1);
    EXPECT_EQ(bad.brightness, 128);
    EXPECT_EQ(bad.step, 1.0);
    EXPECT_EQ(bad.slices_exponent, 5);
    warnings.clear();
    app::load_preferences(dir.file("none.conf"), &warnings);
    EXPECT_TRUE(warnings.empty()) << "a missing file is the defaults, silently";
}

TEST(Preferences, SavingKeepsCommentsUnknownKeysAndWhatTheSessionDidNotChange) {
    TempDir dir;
    const std::string path = dir.file("vis.conf");
    const std::string mine =
        "# my settings\n"
        "step = 0.50\n"        // as typed: 0.5 would be the same value
        "brightness = 1000\n"  // mistyped: read as 128 with a warning
        "future_option = 7\n"  // a key of a later version
        "\n"
        "renderer = raycast-2\n"
        "preview_size = 96  \n";  // trailing blanks
    write_text(path, mine);
    std::vector<std::string> warnings;
    const app::Preferences loaded = app::load_preferences(path, &warnings);
    ASSERT_EQ(warnings.size(), 2u) << "the brightness and the unknown key";
    // Nothing changed: the file stays as it was, to the byte.
    app::save_preferences(loaded, path, &loaded);
    EXPECT_EQ(read_text(path), mine);
    // The session changed the renderer and the texture size.
    app::Preferences now = loaded;
    now.renderer = "shearwarp";
    now.texture_size_exponent = 7;
    app::save_preferences(now, path, &loaded);
    EXPECT_EQ(read_text(path),
              "# my settings\nstep = 0.50\nbrightness = 1000\nfuture_option = 7\n\n"
              "renderer = shearwarp\npreview_size = 96  \ntexture_size_exponent = 7\n");
    // The brightness changed in the session: its mistyped line is replaced.
    app::Preferences later = now;
    later.brightness = 90;
    app::save_preferences(later, path, &now);
    const std::string text = read_text(path);
    EXPECT_NE(text.find("\nbrightness = 90\n"), std::string::npos) << text;
    EXPECT_NE(text.find("future_option = 7"), std::string::npos);
    warnings.clear();
    const app::Preferences back = app::load_preferences(path, &warnings);
    ASSERT_EQ(warnings.size(), 1u) << "only the unknown key's warning";
    EXPECT_EQ(app::preferences_to_text(back), app::preferences_to_text(later));
    // A file far larger than preferences (a --prefs naming the wrong file) is refused.
    {
        std::ofstream big(dir.file("big.conf"), std::ios::binary);
        big << std::string((1 << 20) + 10, 'x');
    }
    EXPECT_THROW(app::save_preferences(later, dir.file("big.conf"), &now), InputError);
    EXPECT_EQ(read_text(dir.file("big.conf")).size(), size_t((1 << 20) + 10)) << "untouched";
    // Without a file: every preference, as before.
    EXPECT_EQ(app::merge_preferences_text("", later, &now), app::preferences_to_text(later));
}

}  // namespace
}  // namespace vvis::test
