// Classification bench: build times of the compiled tables and their error against exact
// evaluation (issue 3, acceptance 6).
//
//   build/bench_classify [--runs R]
//
// - material table (256..4096 density bins x 256 gradient bins): build time, and the error
//   of nearest-bin lookup against exact first-fit evaluation at 10^6 random samples;
// - pre-integration table for 256, 1024, 4096 bins: opacity only, vvis mean-value colour,
//   attenuated colour (O(bins^2) by the diagonal sweep);
// - the 1D pre-integration table's error against exact 2D segment integration for a TF
//   whose boxes depend on the gradient length (what vvis's pre-integrated renderers lose).
// Medians of R runs (default 3).
#include <algorithm>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <functional>
#include <random>
#include <string>
#include <vector>

#include "bench_util.h"
#include "classify/material_table.h"
#include "classify/preintegration.h"
#include "classify/segment.h"
#include "classify/tf_xml.h"

using namespace vvis;

namespace {

using vvis::bench::median_ms;

// The documented example TF (docs/transfer-function.md) plus a bone box.
const char* kTf = R"(<vvis-transfer-function version="1">
  <box description="skin"><density min="0.20" max="0.35"/><gradient min="0.05" max="1"/>
    <emissive r="0.05" g="0.02" b="0"/><diffuse r="0.9" g="0.6" b="0.5"/>
    <specular r="0.3" g="0.3" b="0.3"/><glossiness value="20"/><absorptivity value="0.5"/></box>
  <curve description="ramp">
    <point density="0.44" r="1" g="1" b="1" opacity="0"/>
    <point density="0.56" r="1" g="0.9" b="0.8" opacity="1"/>
    <shading ambient="0.2" diffuse="0.7" specular="0.3" exponent="20"/></curve>
  <box description="bone"><density min="0.6" max="1"/><gradient min="0" max="1"/>
    <emissive r="0.2" g="0.2" b="0.2"/><diffuse r="1" g="1" b="0.9"/><absorptivity value="3"/></box>
</vvis-transfer-function>)";

}  // namespace

int main(int argc, char** argv) {
    int runs = 3;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        if (a == "--runs" && i + 1 < argc)
            runs = std::max(1, bench::parse_int(argv[++i], "--runs"));
        else {
            std::fprintf(stderr, "usage: %s [--runs R]\n", argv[0]);
            return 2;
        }
    }
    const TransferFunction tf = parse_transfer_function(kTf, "bench");
    const double sx = 1.0;

    std::printf(
        "## Material table (x 256 gradient bins): nearest-bin lookup vs exact, 10^6 random "
        "samples\n\n");
    std::printf(
        "| density bins | build ms | mean abs tau error | max abs tau error | samples off by > "
        "1e-3 |\n|---|---|---|---|---|\n");
    for (int bins : {256, 1024, 4096}) {
        std::fprintf(stderr, "bench_classify: material table %d\n", bins);
        MaterialTable table;
        const double ms = median_ms(runs, [&] { table = MaterialTable(tf, sx, bins, 256); });
        std::mt19937_64 rng(1);
        std::uniform_real_distribution<double> u(0, 1);
        double sum = 0, worst = 0;
        int64_t off = 0;
        const int n = 1000000;
        for (int s = 0; s < n; ++s) {
            const double d = u(rng), g = u(rng);
            const double e =
                std::fabs(double(table.lookup(float(d), float(g)).tau) - tf.evaluate(d, g, sx).tau);
            sum += e;
            worst = std::max(worst, e);
            off += e > 1e-3;
        }
        std::printf("| %d | %.1f | %.3g | %.3g | %.2f %% |\n", bins, ms, sum / n, worst,
                    100.0 * off / n);
    }

    std::printf("\n## Pre-integration table build (delta = 1 voxel)\n\n");
    std::printf(
        "| bins | opacity only ms | + mean-value colour ms | + attenuated colour ms "
        "|\n|---|---|---|---|\n");
    for (int bins : {256, 1024, 4096}) {
        std::fprintf(stderr, "bench_classify: pre-integration %d\n", bins);
        PreIntegrationOptions o;
        o.bins = bins;
        o.delta = 1.0;
        double t[3] = {-1, -1, -1};
        const PreIntegrationColor modes[3] = {PreIntegrationColor::None,
                                              PreIntegrationColor::MeanValue,
                                              PreIntegrationColor::Attenuated};
        for (int m = 0; m < 3; ++m) {
            o.color = modes[m];
            t[m] = median_ms(runs, [&] { PreIntegrationTable table(tf, sx, o); });
        }
        std::printf("| %d | %.1f | %.1f | %.1f |\n", bins, t[0], t[1], t[2]);
    }

    std::printf(
        "\n## 1D pre-integration (gradient ranges ignored) vs exact 2D segment integration\n\n");
    {
        PreIntegrationOptions o;
        o.bins = 256;
        o.delta = 1.0;
        const PreIntegrationTable table(tf, sx, o);
        const SegmentIntegrator exact(tf, sx);
        std::mt19937_64 rng(2);
        std::uniform_real_distribution<float> u(0, 1);
        double sum_a = 0, worst_a = 0, sum_c = 0, worst_c = 0;
        const int n = 100000;
        for (int s = 0; s < n; ++s) {
            const float d0 = u(rng), g0 = u(rng) * 0.2f;  // low gradients: the skin box is off
            const float d1 = std::clamp(d0 + (u(rng) - 0.5f) * 0.1f, 0.0f, 1.0f);
            const float g1 = std::clamp(g0 + (u(rng) - 0.5f) * 0.05f, 0.0f, 1.0f);
            const RgbaD e = exact.integrate({d0, g0, {}}, {d1, g1, {}}, o.delta, {});
            const PreIntegrated p = table.lookup(d0, d1);
            const double da = std::fabs(p.alpha - e.a), dc = std::fabs(p.emission.r - e.r);
            sum_a += da;
            worst_a = std::max(worst_a, da);
            sum_c += dc;
            worst_c = std::max(worst_c, dc);
        }
        std::printf(
            "%d random unlit segments (length 1 voxel, densities within 0.05, gradient < 0.2):\n\n",
            n);
        std::printf("| | mean abs error | max abs error |\n|---|---|---|\n");
        std::printf("| opacity | %.3g | %.3g |\n| emission (red) | %.3g | %.3g |\n", sum_a / n,
                    worst_a, sum_c / n, worst_c);
    }
    return 0;
}
