#include <gtest/gtest.h>
#include <tbb/task_arena.h>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <limits>
#include <numeric>
#include <sstream>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/generators.h"
#include "core/gradient.h"
#include "core/histogram.h"
#include "test_util.h"

namespace vvis {

namespace {
int64_t sum(const std::vector<int64_t>& v) {
    return std::accumulate(v.begin(), v.end(), int64_t(0));
}

std::vector<std::string> read_lines(const std::string& path) {
    std::ifstream f(path);
    std::vector<std::string> lines;
    for (std::string line; std::getline(f, line);) lines.push_back(line);
    return lines;
}

// Width and height from a PNG's IHDR chunk (big-endian, after the 8-byte signature).
void png_size(const std::string& path, uint32_t* w, uint32_t* h, int* colour_type) {
    std::ifstream f(path, std::ios::binary);
    std::vector<unsigned char> b(33);
    f.read(reinterpret_cast<char*>(b.data()), 33);
    ASSERT_EQ(f.gcount(), 33);
    const unsigned char sig[8] = {0x89, 'P', 'N', 'G', '\r', '\n', 0x1a, '\n'};
    ASSERT_TRUE(std::equal(sig, sig + 8, b.begin()));
    ASSERT_EQ(std::string(b.begin() + 12, b.begin() + 16), "IHDR");
    *w = uint32_t(b[16]) << 24 | uint32_t(b[17]) << 16 | uint32_t(b[18]) << 8 | b[19];
    *h = uint32_t(b[20]) << 24 | uint32_t(b[21]) << 16 | uint32_t(b[22]) << 8 | b[23];
    *colour_type = b[25];
}
}  // namespace

TEST(Histogram, LowRange16BitDataFillsTheBinsOfItsOwnRange) {
    // Values 0..2149 of 0..65535 (as the dipy MRI): over [0, 1] they fell into 9 of 256 bins.
    Volume vol({2150, 1, 1}, VoxelType::UInt16);
    for (int i = 0; i < 2150; ++i) vol.voxels<uint16_t>()[i] = uint16_t(i);
    vol.update_value_range();
    const Histogram1D full = compute_histogram(vol, 256);
    EXPECT_EQ(std::count_if(full.counts.begin(), full.counts.end(), [](int64_t c) { return c; }),
              9);
    const DensityRange r = data_density_range(vol, 256);
    const Histogram1D h = compute_histogram(vol, 256, r);
    EXPECT_EQ(sum(h.counts), 2150);
    // Whole levels per bin: ceil(2150 / 256) = 9, so 238 full bins and one of 8, no comb.
    for (int b = 0; b < 238; ++b) ASSERT_EQ(h.counts[size_t(b)], 9) << b;
    EXPECT_EQ(h.counts[238], 8);
    // The edges lie half a level from the values, in data units too.
    EXPECT_NEAR(h.to_data_units(h.density_low(0)), -0.5, 1e-6);
    EXPECT_NEAR(h.to_data_units(h.density_high(0)), 8.5, 1e-6);
    // The 2D histogram uses the same range.
    const GradientField g = compute_gradients(vol);
    const Histogram2D h2 = compute_histogram_2d(vol, g, 256, 16, r);
    int64_t first_row = 0;
    for (int c = 0; c < 16; ++c) first_row += h2.count(0, c);
    EXPECT_EQ(first_row, 9);
    // Fewer levels than bins (labels 0..9 in int16): each level its own bin; the range was
    // widened to 256 levels, 10 of 256 bins used, the TF editor squeezed into a corner.
    Volume labels({10, 1, 1}, VoxelType::Int16);
    for (int i = 0; i < 10; ++i) labels.voxels<int16_t>()[i] = int16_t(-1000 + i);
    labels.update_value_range();
    const DensityRange lr = data_density_range(labels, 256);
    EXPECT_NEAR(lr.lo, -0.5 / 9, 1e-9);  // int16 densities span min..max: 1/9 a level
    EXPECT_NEAR(lr.hi, 1 + 0.5 / 9, 1e-9);
    const Histogram1D lh = compute_histogram(labels, 256, lr);
    EXPECT_EQ(std::count(lh.counts.begin(), lh.counts.end(), int64_t(1)), 10);
    // 12-bit data with a stray value beyond 4095 (density 1): the range is 0..4095, the
    // stray one in the last bin (the range used to reach 60000, 5 bins non-empty).
    Volume ct({4097, 1, 1}, VoxelType::UInt16);
    for (int i = 0; i < 4096; ++i) ct.voxels<uint16_t>()[i] = uint16_t(i);
    ct.voxels<uint16_t>()[4096] = 60000;
    ct.set_bits_stored(12);
    ct.update_value_range();
    const DensityRange cr = data_density_range(ct, 256);
    EXPECT_NEAR(ct.density_low() + cr.lo * (ct.density_high() - ct.density_low()), -0.5, 1e-6);
    EXPECT_NEAR(ct.density_low() + cr.hi * (ct.density_high() - ct.density_low()), 4095.5, 1e-6);
    const Histogram1D ch = compute_histogram(ct, 256, cr);
    EXPECT_EQ(ch.counts[0], 16);
    EXPECT_EQ(ch.counts[255], 17) << "16 levels and the stray value";
    // Every value beyond the clamp: all density 1, the default range.
    Volume high({3, 1, 1}, VoxelType::UInt16);
    for (int i = 0; i < 3; ++i) high.voxels<uint16_t>()[i] = uint16_t(5000 + i);
    high.set_bits_stored(12);
    high.update_value_range();
    EXPECT_EQ(data_density_range(high, 256).lo, 0.0);
    EXPECT_EQ(data_density_range(high, 256).hi, 1.0);
    // 8-bit and float data keep [0, 1].
    Volume u8({4, 1, 1}, VoxelType::UInt8);
    u8.update_value_range();
    EXPECT_EQ(data_density_range(u8, 256).lo, 0.0);
    EXPECT_EQ(data_density_range(u8, 256).hi, 1.0);
}

TEST(Histogram, UInt8ValuesGetTheirOwnBins) {
    Volume vol({256, 2, 1}, VoxelType::UInt8);
    for (int i = 0; i < 256; ++i) {
        vol.voxels<uint8_t>()[i] = uint8_t(i);
        vol.voxels<uint8_t>()[256 + i] = i < 100 ? 7 : 255;
    }
    vol.update_value_range();
    const Histogram1D h = compute_histogram(vol);
    ASSERT_EQ(h.bins(), 256);
    EXPECT_EQ(h.total, 512);
    EXPECT_EQ(sum(h.counts), 512);
    EXPECT_EQ(h.counts[7], 101);
    EXPECT_EQ(h.counts[255], 157);
    EXPECT_EQ(h.counts[0], 1);
    EXPECT_EQ(h.counts[128], 1);
    EXPECT_EQ(h.max_count(), 157);
}

TEST(Histogram, TwelveBitDataAndFewBins) {
    Volume vol({4, 1, 1}, VoxelType::UInt16);
    vol.set_bits_stored(12);  // density over 0..4095
    const uint16_t values[4] = {0, 1023, 1024, 4095};
    for (int i = 0; i < 4; ++i) vol.voxels<uint16_t>()[i] = values[i];
    vol.update_value_range();
    const Histogram1D h = compute_histogram(vol, 4);
    // densities 0, 0.2498, 0.2501, 1 -> bins 0, 0, 1, 3
    EXPECT_EQ(h.counts, (std::vector<int64_t>{2, 1, 0, 1}));
}

TEST(Histogram, NaNVoxelsAreDensityZero) {
    Volume vol({5, 1, 1}, VoxelType::Float32);
    float* p = vol.voxels<float>();
    p[0] = 0, p[1] = std::numeric_limits<float>::quiet_NaN(), p[2] = 5, p[3] = 10, p[4] = 10;
    vol.update_value_range();
    const Histogram1D h = compute_histogram(vol, 10);
    EXPECT_EQ(h.counts[0], 2);
    EXPECT_EQ(h.counts[5], 1);
    EXPECT_EQ(h.counts[9], 2);
    EXPECT_EQ(h.total, 5);
}

TEST(Histogram, CountsSumToVoxelCountAndIgnoreThreads) {
    const Volume vol = make_marschner_lobb(33, VoxelType::UInt16);
    const GradientField g = compute_gradients(vol);
    Histogram1D one, two;
    Histogram2D one2, two2;
    tbb::task_arena(1).execute([&] {
        one = compute_histogram(vol);
        one2 = compute_histogram_2d(vol, g);
    });
    tbb::task_arena(2).execute([&] {
        two = compute_histogram(vol);
        two2 = compute_histogram_2d(vol, g);
    });
    EXPECT_EQ(sum(one.counts), vol.voxel_count());
    EXPECT_EQ(sum(one2.counts), vol.voxel_count());
    EXPECT_EQ(one.counts, two.counts);
    EXPECT_EQ(one2.counts, two2.counts);
    EXPECT_EQ(one2.gradient_max, g.max_length);
}

TEST(Histogram, GradientAxisIsSquareRoot) {
    EXPECT_EQ(gradient_bin(0.0, 2.0, 256), 0);
    EXPECT_EQ(gradient_bin(0.5, 2.0, 256), 128);      // sqrt(1/4) = 0.5
    EXPECT_EQ(gradient_bin(2.0, 2.0, 256), 255);      // g_max in the last bin
    EXPECT_EQ(gradient_bin(2.0 * 0.01, 2.0, 10), 1);  // sqrt(0.01) = 0.1
    EXPECT_EQ(gradient_bin(1.0, 0.0, 256), 0);        // constant volume
    EXPECT_EQ(density_bin(1.0, 256), 255);
    EXPECT_EQ(density_bin(0.5, 256), 128);
}

TEST(Histogram, TwoDimensionalCellsOfARamp) {
    // A ramp along x: constant gradient g = g_max everywhere, so every voxel lands in the
    // last gradient bin and the density bin of its value.
    Volume vol = make_ramp({5, 2, 2}, VoxelType::UInt8, {}, 51, 0, 0);  // 0, 51, ... 204
    const GradientField g = compute_gradients(vol);
    const Histogram2D h = compute_histogram_2d(vol, g, 4, 4);
    // densities 0, .2, .4, .6, .8 in 4 bins: 0, 0, 1, 2, 3; 4 voxels (2 x 2) per value.
    const int64_t expected[4] = {8, 4, 4, 4};
    for (int d = 0; d < 4; ++d) {
        EXPECT_EQ(h.count(d, 3), expected[d]) << d;
        for (int c = 0; c < 3; ++c) EXPECT_EQ(h.count(d, c), 0);
    }
    EXPECT_EQ(h.total, 20);
    EXPECT_DOUBLE_EQ(h.gradient_edge(2), double(g.max_length) * 0.25);
}

TEST(Histogram, RenderTwoDimensionalOriginLowerLeft) {
    Histogram2D h;
    h.density_bins = 4, h.gradient_bins = 3;
    h.counts.assign(12, 0);
    h.counts[0] = 100;        // density 0, gradient 0
    h.counts[2 + 3 * 3] = 9;  // density 3 (top), gradient 2 (right)
    const Grey8Image img = render_histogram_2d(h);
    ASSERT_EQ(img.width, 3);
    ASSERT_EQ(img.height, 4);
    EXPECT_EQ(img.at(0, 3), 0);    // the fullest cell is black, at the lower left
    EXPECT_EQ(img.at(1, 1), 255);  // empty is white
    const int expected = int(std::lround(255.0 * (1.0 - std::log(10.0) / std::log(101.0))));
    EXPECT_EQ(img.at(2, 0), expected);
}

TEST(Histogram, RenderBarPlot) {
    Histogram1D h;
    h.counts = {0, 1000, 10, 0};
    const Grey8Image lin = render_histogram(h, 8, 100, false);
    // Column x shows bin x / 2. Bin 1 fills the height, bin 2 (10/1000) gets 1 pixel.
    EXPECT_EQ(lin.at(2, 0), 0);
    EXPECT_EQ(lin.at(3, 99), 0);
    EXPECT_EQ(lin.at(4, 99), 0);
    EXPECT_EQ(lin.at(4, 98), 255);
    EXPECT_EQ(lin.at(0, 99), 255);  // empty bin: no bar
    const Grey8Image logp = render_histogram(h, 8, 100, true);
    const int bar = int(std::lround(100 * std::log1p(10.0) / std::log1p(1000.0)));  // 35
    EXPECT_EQ(logp.at(4, 100 - bar), 0);
    EXPECT_EQ(logp.at(4, 99 - bar), 255);
}

TEST(Histogram, WritesPngAndCsv) {
    test::TempDir dir;
    Volume vol = make_ramp({4, 1, 1}, VoxelType::UInt8, {}, 85, 0, 0);  // 0 85 170 255
    vol.set_rescale(2, -1000);
    const Histogram1D h = compute_histogram(vol);
    write_histogram_png(h, dir.file("h.png"));
    uint32_t w = 0, ht = 0;
    int colour = -1;
    png_size(dir.file("h.png"), &w, &ht, &colour);
    EXPECT_EQ(w, 512u);
    EXPECT_EQ(ht, 200u);
    EXPECT_EQ(colour, 0);  // greyscale

    write_histogram_csv(h, dir.file("h.csv"));
    const auto lines = read_lines(dir.file("h.csv"));
    ASSERT_EQ(lines.size(), 257u);
    EXPECT_EQ(lines[0], "bin,density_low,density_high,data_low,data_high,count");
    // Data units: stored 0..255 -> -1000 .. -490, density d -> -1000 + 510 d.
    const auto expect_row = [&](size_t line, int bin, int64_t count) {
        int b = -1;
        double dl, dh, xl, xh;
        long long c = -1;
        ASSERT_EQ(
            std::sscanf(lines[line].c_str(), "%d,%lf,%lf,%lf,%lf,%lld", &b, &dl, &dh, &xl, &xh, &c),
            6)
            << lines[line];
        EXPECT_EQ(b, bin);
        EXPECT_DOUBLE_EQ(dl, bin / 256.0);
        EXPECT_DOUBLE_EQ(dh, (bin + 1) / 256.0);
        EXPECT_NEAR(xl, -1000 + 510 * bin / 256.0, 1e-5);
        EXPECT_NEAR(xh, -1000 + 510 * (bin + 1) / 256.0, 1e-5);
        EXPECT_EQ(c, count);
    };
    expect_row(1, 0, 1);
    expect_row(2, 1, 0);
    expect_row(86, 85, 1);
    expect_row(171, 170, 1);
    expect_row(256, 255, 1);
    EXPECT_EQ(lines[256], "255,0.99609375,1,-491.992188,-490,1");

    const GradientField g = compute_gradients(vol);
    const Histogram2D h2 = compute_histogram_2d(vol, g);
    write_histogram_2d_png(h2, dir.file("h2.png"));
    png_size(dir.file("h2.png"), &w, &ht, &colour);
    EXPECT_EQ(w, 256u);
    EXPECT_EQ(ht, 256u);
    write_histogram_2d_csv(h2, dir.file("h2.csv"));
    const auto rows = read_lines(dir.file("h2.csv"));
    ASSERT_EQ(rows.size(), 5u);  // header + 4 non-zero cells
    EXPECT_EQ(rows[0],
              "density_bin,gradient_bin,density_low,density_high,gradient_low,gradient_high,"
              "count");
    int64_t total = 0;
    for (size_t r = 1; r < rows.size(); ++r)
        total += std::stoll(rows[r].substr(rows[r].rfind(',') + 1));
    EXPECT_EQ(total, 4);
}

TEST(Histogram, CsvToMissingFolderIsInputError) {
    Histogram1D h;
    h.counts = {1};
    try {
        write_histogram_csv(h, "/nonexistent-vvis-dir/h.csv");
        FAIL() << "no error";
    } catch (const InputError& e) {
        EXPECT_NE(std::string(e.what()).find("/nonexistent-vvis-dir/h.csv"), std::string::npos);
        EXPECT_EQ(e.field(), "output");
    }
}

}  // namespace vvis
