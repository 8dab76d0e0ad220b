// The vvis command line end to end: `info` on every shared volume, `convert` of a TIFF
// series to other formats with identical voxels, `histogram`, and exit status 2 with a
// message naming the file and the field for bad input.
#include <gtest/gtest.h>
#include <tiffio.h>

#include <algorithm>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <sstream>

#include "core/generators.h"
#include "core/volume_io.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::run_vvis;
using test::shared_data;
using test::TempDir;

std::string quoted(const std::string& s) {
    return "'" + s + "'";
}

// What `vvis info` must print for each shared volume (../shared/data/README.md).
struct InfoCase {
    const char* file;
    const char* dims;
    const char* type;
    const char* spacing;
};

TEST(Cli, InfoMatchesTheDataReadme) {
    const InfoCase cases[] = {
        {"brainsmall.dat", "128 x 128 x 84", "uint8", "1 1 1"},
        {"itk_t1_head.nii.gz", "128 x 128 x 62", "int16", "2 2 3"},
        {"nibabel_anatomical_be.nii", "33 x 41 x 25", "int16", "2 2 2"},
        {"heart_ct.fld", "32 x 32 x 12", "uint8", "1 1 1"},  // 1 1 4 is not in the file
        {"nut.nhdr", "68 x 41 x 59", "uint8", "1 1 1"},
        {"h2o_density_response.nrrd", "64 x 64 x 64", "float32", "0.165368 0.165368 0.165368"},
        {"dipy_aniso_brain.mhd", "58 x 58 x 24", "uint16", "4 4 5"},
    };
    for (const InfoCase& c : cases) {
        const test::RunResult r = run_vvis("info " + quoted(shared_data(c.file)));
        ASSERT_EQ(r.status, 0) << c.file << "\n" << r.output;
        EXPECT_NE(r.output.find(std::string("dimensions:    ") + c.dims), std::string::npos)
            << c.file << "\n"
            << r.output;
        EXPECT_NE(r.output.find(std::string("voxel type:    ") + c.type), std::string::npos)
            << c.file << "\n"
            << r.output;
        EXPECT_NE(r.output.find(std::string("spacing:       ") + c.spacing), std::string::npos)
            << c.file << "\n"
            << r.output;
    }
    const test::RunResult sample =
        run_vvis("info " + quoted(test::source_path("data/brainsmall.dat")));
    EXPECT_EQ(sample.status, 0);
    EXPECT_NE(sample.output.find("value range:   0 .. 202"), std::string::npos) << sample.output;
    const test::RunResult spaced =
        run_vvis("info --spacing 1,1,4 " + quoted(shared_data("heart_ct.fld")));
    EXPECT_NE(spaced.output.find("spacing:       1 1 4"), std::string::npos) << spaced.output;
}

// Writes one greyscale page per slice with libtiff: 8 or 16 bits, value v(x, y, z).
void write_slice(const std::string& path, int w, int h, int bits, int z) {
    TIFF* tif = TIFFOpen(path.c_str(), "w");
    ASSERT_NE(tif, nullptr);
    TIFFSetField(tif, TIFFTAG_IMAGEWIDTH, uint32_t(w));
    TIFFSetField(tif, TIFFTAG_IMAGELENGTH, uint32_t(h));
    TIFFSetField(tif, TIFFTAG_BITSPERSAMPLE, uint16_t(bits));
    TIFFSetField(tif, TIFFTAG_SAMPLESPERPIXEL, uint16_t(1));
    TIFFSetField(tif, TIFFTAG_PHOTOMETRIC, PHOTOMETRIC_MINISBLACK);
    TIFFSetField(tif, TIFFTAG_ROWSPERSTRIP, uint32_t(h));
    std::vector<uint8_t> data(size_t(w) * h * (bits / 8));
    for (int y = 0; y < h; ++y)
        for (int x = 0; x < w; ++x) {
            const unsigned v = unsigned(x * 7 + y * 13 + z * 1000 + 3);
            if (bits == 8)
                data[size_t(y) * w + x] = uint8_t(v);
            else
                reinterpret_cast<uint16_t*>(data.data())[size_t(y) * w + x] = uint16_t(v);
        }
    ASSERT_GE(TIFFWriteEncodedStrip(tif, 0, data.data(), tmsize_t(data.size())), 0);
    TIFFClose(tif);
}

TEST(Cli, TiffSeriesConvertsToDatNrrdNiftiWithIdenticalVoxels) {
    for (int bits : {8, 16}) {
        TempDir dir;
        std::string inputs;
        for (int z = 1; z <= 11; ++z) {  // slice2 must come before slice10
            const std::string name = dir.file("slice" + std::to_string(z) + ".tif");
            write_slice(name, 20, 9, bits, z);
            inputs += " " + quoted(name);
        }
        const Volume series =
            read_volume(dir.file("slice*.tif"), ReadOptions{Spacing{0.5, 0.5, 2}, "", ""});
        ASSERT_EQ(series.dims(), (Dims{20, 9, 11}));
        // Natural order: voxel (0,0,z) holds slice z+1's value.
        EXPECT_EQ(series.stored_value(series.index(0, 0, 1)),
                  double((2 * 1000 + 3) & (bits == 8 ? 0xff : 0xffff)));
        for (const char* out : {"v.dat", "v.nrrd", "v.nii.gz"}) {
            const test::RunResult r =
                run_vvis("convert" + inputs + " --spacing 0.5,0.5,2 -o " + quoted(dir.file(out)));
            ASSERT_EQ(r.status, 0) << r.output;
            const Volume back = read_volume(dir.file(out));
            EXPECT_EQ(back.dims(), series.dims()) << out;
            EXPECT_EQ(back.type(), bits == 8 ? VoxelType::UInt8 : VoxelType::UInt16) << out;
            EXPECT_EQ(back.spacing(), (Spacing{0.5, 0.5, 2})) << out;
            ASSERT_EQ(back.byte_count(), series.byte_count());
            EXPECT_EQ(std::memcmp(back.bytes(), series.bytes(), back.byte_count()), 0) << out;
        }
        // A quoted glob works as well as the shell's expansion.
        const test::RunResult g = run_vvis("convert " + quoted(dir.file("slice*.tif")) + " -o " +
                                           quoted(dir.file("g.nrrd")));
        ASSERT_EQ(g.status, 0) << g.output;
        const Volume glob = read_volume(dir.file("g.nrrd"));
        EXPECT_EQ(std::memcmp(glob.bytes(), series.bytes(), glob.byte_count()), 0);
    }
}

// vvis generate writes the generators' volumes as they are in memory, in any writable format;
// bad kinds, sizes, types and formats exit 2 before anything is made.
TEST(Cli, GenerateWritesTheTestVolumes) {
    TempDir dir;
    struct Case {
        const char* args;
        const char* file;
        Volume expected;
    };
    const Case cases[] = {
        {"ml 17", "ml.nrrd", make_marschner_lobb(17)},
        {"sphere 12 --type uint16", "s.mhd", make_test_sphere(12, VoxelType::UInt16)},
        {"ml 9 --type float32 --gzip", "f.nhdr", make_marschner_lobb(9, VoxelType::Float32)}};
    for (const Case& c : cases) {
        SCOPED_TRACE(c.args);
        const test::RunResult r =
            run_vvis(std::string("generate ") + c.args + " -o " + quoted(dir.file(c.file)));
        ASSERT_EQ(r.status, 0) << r.output;
        const Volume back = read_volume(dir.file(c.file));
        EXPECT_EQ(back.dims(), c.expected.dims());
        EXPECT_EQ(back.type(), c.expected.type());
        ASSERT_EQ(back.byte_count(), c.expected.byte_count());
        EXPECT_EQ(std::memcmp(back.bytes(), c.expected.bytes(), back.byte_count()), 0);
    }
    for (const char* bad :
         {"cube 8 -o x.nrrd", "ml 1 -o x.nrrd", "ml 5000 -o x.nrrd", "ml 8 -o x.png",
          "ml 8 -o x.dat --gzip", "ml 8 --type int8 -o x.nrrd"}) {
        SCOPED_TRACE(bad);
        const std::string args = bad;
        const size_t o = args.find("-o ") + 3, end = args.find(' ', o);
        const std::string name = args.substr(o, end - o);
        const test::RunResult r =
            run_vvis("generate " + args.substr(0, o) + quoted(dir.file(name)) +
                     (end == std::string::npos ? "" : args.substr(end)));
        EXPECT_EQ(r.status, 2) << r.output;
        EXPECT_FALSE(std::filesystem::exists(dir.file(name)));
    }
}

TEST(Cli, HistogramWritesPngAndCsv) {
    TempDir dir;
    const std::string vol = quoted(test::source_path("data/brainsmall.dat"));
    ASSERT_EQ(run_vvis("histogram " + vol + " -o " + quoted(dir.file("h.png")) + " --csv " +
                       quoted(dir.file("h.csv")))
                  .status,
              0);
    ASSERT_EQ(run_vvis("histogram --2d " + vol + " -o " + quoted(dir.file("h2.png"))).status, 0);
    for (const char* png : {"h.png", "h2.png"}) {
        std::ifstream f(dir.file(png), std::ios::binary);
        char sig[8] = {};
        f.read(sig, 8);
        EXPECT_EQ(std::memcmp(sig, "\x89PNG\r\n\x1a\n", 8), 0) << png;
    }
    std::ifstream csv(dir.file("h.csv"));
    std::string line;
    std::getline(csv, line);  // header
    long long total = 0;
    int rows = 0;
    while (std::getline(csv, line)) {
        total += std::stoll(line.substr(line.rfind(',') + 1));
        ++rows;
    }
    EXPECT_EQ(rows, 256);
    EXPECT_EQ(total, 128LL * 128 * 84);
    // --gradient: the 2D histogram's gradient axis from the five-point differences.
    const auto two_d = [&](const std::string& extra, const std::string& out) {
        return run_vvis("histogram --2d " + vol + " -o " + quoted(dir.file(out)) + extra);
    };
    ASSERT_EQ(two_d("", "c.csv").status, 0);
    const test::RunResult four = two_d(" --gradient fourth-order", "f.csv");
    ASSERT_EQ(four.status, 0) << four.output;
    EXPECT_NE(test::read_binary(dir.file("c.csv")), test::read_binary(dir.file("f.csv")));
    const test::RunResult bad = two_d(" --gradient sobel", "b.csv");
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.output.find("fourth-order"), std::string::npos) << bad.output;
}

// Each bad input: exit status 2, and the message names the file and the field.
struct BadCase {
    const char* name;
    const char* header_name;  // file written into the temp folder ("" = none)
    const char* header;
    const char* data_name;  // raw data file written beside it ("" = none)
    size_t data_bytes;
    const char* field;  // expected in the message
};

TEST(Cli, BadInputExitsWithStatus2NamingFileAndField) {
    const BadCase cases[] = {
        {"missing raw", "a.dat", "ObjectFileName: gone.raw\nResolution: 4 4 4\nFormat: UCHAR\n", "",
         0, "gone.raw"},
        {"truncated raw", "b.dat", "ObjectFileName: b.raw\nResolution: 4 4 4\nFormat: UCHAR\n",
         "b.raw", 10, "b.raw"},
        {"two numbers", "c.dat", "ObjectFileName: c.raw\nResolution: 256 256\nFormat: UCHAR\n",
         "c.raw", 64, "Resolution"},
        {"zero", "d.dat", "ObjectFileName: d.raw\nResolution: 4 0 4\nFormat: UCHAR\n", "d.raw", 64,
         "Resolution"},
        {"negative", "e.dat", "ObjectFileName: e.raw\nResolution: 4 -4 4\nFormat: UCHAR\n", "e.raw",
         64, "Resolution"},
        {"overflow", "f.dat",
         "ObjectFileName: f.raw\nResolution: 4000000000 4000000000 4000000000\nFormat: UCHAR\n",
         "f.raw", 64, "Resolution"},
        {"unknown Format", "g.dat", "ObjectFileName: g.raw\nResolution: 4 4 4\nFormat: COMPLEX\n",
         "g.raw", 64, "Format"},
        {"unknown data=", "h.fld",
         "# "
         "AVS\nndim=3\ndim1=4\ndim2=4\ndim3=4\nnspace=3\nveclen=1\ndata=double\nfield="
         "uniform\n\f\f",
         "", 0, "data"},
        {"NRRD encoding", "i.nrrd",
         "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: bzip2\n\n", "", 0,
         "encoding"},
        {"corrupt gzip", "j.nrrd",
         "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 4 4 4\nencoding: gzip\n\n"
         "\x1f\x8b\x08\x00\x00\x00\x00\x00\x00\x03garbage-not-deflate",
         "", 0, "j.nrrd"},
        {"huge header", "k.nrrd",
         "NRRD0004\ntype: uchar\ndimension: 3\nsizes: 100000 100000 100000\nencoding: raw\n\n", "",
         0, "sizes"},
    };
    for (const BadCase& c : cases) {
        TempDir dir;
        test::write_text(dir.file(c.header_name), c.header);
        if (*c.data_name) test::write_text(dir.file(c.data_name), std::string(c.data_bytes, 'x'));
        const test::RunResult r = run_vvis("info " + quoted(dir.file(c.header_name)));
        EXPECT_EQ(r.status, 2) << c.name << "\n" << r.output;
        EXPECT_NE(r.output.find(c.header_name), std::string::npos) << c.name << "\n" << r.output;
        EXPECT_NE(r.output.find(c.field), std::string::npos) << c.name << "\n" << r.output;
        // convert refuses the same input and writes nothing.
        const test::RunResult cv = run_vvis("convert " + quoted(dir.file(c.header_name)) + " -o " +
                                            quoted(dir.file("out.nrrd")));
        EXPECT_EQ(cv.status, 2) << c.name;
        std::ifstream written(dir.file("out.nrrd"));
        EXPECT_FALSE(written.good()) << c.name << ": an output was written";
    }
}

TEST(Cli, PathsThatAreNotVolumes) {
    TempDir dir;
    const test::RunResult missing = run_vvis("info " + quoted(dir.file("nothing.nrrd")));
    EXPECT_EQ(missing.status, 2);
    EXPECT_NE(missing.output.find("nothing.nrrd: path"), std::string::npos) << missing.output;
    const test::RunResult folder = run_vvis("info " + quoted(dir.path()));
    EXPECT_EQ(folder.status, 2);
    EXPECT_NE(folder.output.find("is a directory"), std::string::npos) << folder.output;
    test::write_text(dir.file("x.unknown"), "hello");
    const test::RunResult unknown = run_vvis("info " + quoted(dir.file("x.unknown")));
    EXPECT_EQ(unknown.status, 2);
    EXPECT_NE(unknown.output.find("format"), std::string::npos) << unknown.output;
}

TEST(Cli, TiffSlicesOfDifferentSizes) {
    TempDir dir;
    write_slice(dir.file("s1.tif"), 8, 8, 8, 1);
    write_slice(dir.file("s2.tif"), 9, 8, 8, 2);
    const test::RunResult r =
        run_vvis("convert " + quoted(dir.file("s1.tif")) + " " + quoted(dir.file("s2.tif")) +
                 " -o " + quoted(dir.file("o.nrrd")));
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("s2.tif"), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("ImageWidth"), std::string::npos) << r.output;
}

TEST(Cli, BadArgumentsExitWith2) {
    EXPECT_EQ(run_vvis("").status, 2);
    const test::RunResult unknown = run_vvis("frobnicate");
    EXPECT_EQ(unknown.status, 2);
    EXPECT_NE(unknown.output.find("unknown command 'frobnicate'"), std::string::npos)
        << unknown.output;
    EXPECT_NE(unknown.output.find("render"), std::string::npos) << unknown.output;
    EXPECT_EQ(run_vvis("info").status, 2);
    const test::RunResult spacing =
        run_vvis("info --spacing 1,nan,1 " + quoted(shared_data("nut.nhdr")));
    EXPECT_EQ(spacing.status, 2);
    EXPECT_NE(spacing.output.find("--spacing"), std::string::npos) << spacing.output;
    EXPECT_EQ(run_vvis("--help").status, 0);
    EXPECT_EQ(run_vvis("info --help").status, 0);
}

TEST(Cli, TfSuggestFindsBothBoundariesOfNestedSpheres) {
    TempDir dir;
    write_volume(test::nested_spheres_volume(), dir.file("spheres.nrrd"));
    const test::RunResult r =
        run_vvis("tf suggest --count 2 --bins 64 " + quoted(dir.file("spheres.nrrd")) +
                 " --write-tf " + quoted(dir.file("auto.xml")));
    ASSERT_EQ(r.status, 0) << r.output;
    // Rows "rank isovalue stored density score": both boundaries within one bin (200/64).
    std::istringstream lines(r.output);
    std::string line;
    std::getline(lines, line);  // header
    std::vector<double> values;
    for (int i = 0; i < 2 && std::getline(lines, line); ++i) {
        std::istringstream row(line);
        int rank;
        double value;
        row >> rank >> value;
        values.push_back(value);
    }
    ASSERT_EQ(values.size(), 2u) << r.output;
    std::sort(values.begin(), values.end());
    EXPECT_NEAR(values[0], 50, 200.0 / 64) << r.output;
    EXPECT_NEAR(values[1], 150, 200.0 / 64) << r.output;
    const test::RunResult v = run_vvis("tf validate " + quoted(dir.file("auto.xml")));
    EXPECT_EQ(v.status, 0) << v.output;
    test::write_text(dir.file("bad.xml"),
                     "<vvis-transfer-function version=\"1\">\n<blob/>\n</vvis-transfer-function>");
    const test::RunResult bad = run_vvis("tf validate " + quoted(dir.file("bad.xml")));
    EXPECT_EQ(bad.status, 2);
    EXPECT_NE(bad.output.find("bad.xml: line 2, <blob>"), std::string::npos) << bad.output;
    EXPECT_EQ(run_vvis("tf show " + quoted(dir.file("auto.xml"))).status, 0);
}

TEST(Cli, ConvertRefusesToOverwriteItsInput) {
    TempDir dir;
    ASSERT_EQ(
        run_vvis("convert " + quoted(shared_data("nut.nhdr")) + " -o " + quoted(dir.file("n.nrrd")))
            .status,
        0);
    const test::RunResult r =
        run_vvis("convert " + quoted(dir.file("n.nrrd")) + " -o " + quoted(dir.file("n.nrrd")));
    EXPECT_EQ(r.status, 2);
    EXPECT_NE(r.output.find("--output"), std::string::npos) << r.output;
    // The same file under another name: a "./" path and a symbolic link.
    const std::string before = test::read_text(dir.file("n.nrrd"));
    const test::RunResult dot = run_vvis("convert " + quoted(dir.file("n.nrrd")) + " -o " +
                                         quoted(dir.path() + "/./n.nrrd"));
    EXPECT_EQ(dot.status, 2) << dot.output;
    std::filesystem::create_symlink(dir.file("n.nrrd"), dir.file("link.nrrd"));
    const test::RunResult link =
        run_vvis("convert " + quoted(dir.file("n.nrrd")) + " -o " + quoted(dir.file("link.nrrd")));
    EXPECT_EQ(link.status, 2) << link.output;
    EXPECT_NE(link.output.find("is also an input"), std::string::npos) << link.output;
    EXPECT_EQ(test::read_text(dir.file("n.nrrd")), before) << "the input stays as it was";
    // A detached header's data file: n.nhdr keeps its voxels in n.raw, which n.mhd (or
    // n.dat) would write its own data to.
    ASSERT_EQ(
        run_vvis("convert " + quoted(dir.file("n.nrrd")) + " -o " + quoted(dir.file("n.nhdr")))
            .status,
        0);
    const std::string raw = test::read_text(dir.file("n.raw"));
    for (const char* out : {"n.mhd", "n.dat"}) {
        const test::RunResult d =
            run_vvis("convert " + quoted(dir.file("n.nhdr")) + " -o " + quoted(dir.file(out)));
        EXPECT_EQ(d.status, 2) << out << "\n" << d.output;
        EXPECT_NE(d.output.find("n.raw"), std::string::npos) << d.output;
    }
    EXPECT_EQ(test::read_text(dir.file("n.raw")), raw) << "the data file stays as it was";
}

TEST(Cli, ConvertSaysWhatAFormatCannotKeep) {
    TempDir dir;
    const std::string in = quoted(shared_data("dipy_aniso_brain.mhd"));  // uint16
    const auto convert = [&](const std::string& out, const std::string& extra) {
        return run_vvis("convert " + in + " -o " + quoted(dir.file(out)) + extra);
    };
    test::RunResult r = convert("a.mhd", " --bits 12");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("no place for the bits stored"), std::string::npos) << r.output;
    r = convert("a.dat", " --gzip");
    EXPECT_EQ(r.status, 2) << r.output;
    EXPECT_NE(r.output.find("--gzip"), std::string::npos) << r.output;
    // 12 bits kept by NRRD; NIfTI cannot: written, with a warning.
    ASSERT_EQ(convert("ct.nrrd", " --bits 12").status, 0);
    r = run_vvis("convert " + quoted(dir.file("ct.nrrd")) + " -o " + quoted(dir.file("ct.nii")));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("warning: "), std::string::npos) << r.output;
    EXPECT_NE(r.output.find("0..4095"), std::string::npos) << r.output;
    // .den has no spacing (dipy's is 4, 4, 5), a .raw no header: both said.
    r = run_vvis("convert " + quoted(shared_data("nut.nhdr")) + " --spacing 1,1,2 -o " +
                 quoted(dir.file("n.den")));
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("no place for the spacing"), std::string::npos) << r.output;
    r = convert("d.raw", "");
    EXPECT_EQ(r.status, 0) << r.output;
    EXPECT_NE(r.output.find("--raw 58x58x24:uint16:little --spacing 4,4,5"), std::string::npos)
        << r.output;
    // .fld keeps uint16 (as short, with a comment vvis reads back).
    ASSERT_EQ(convert("u.fld", "").status, 0);
    EXPECT_NE(run_vvis("info " + quoted(dir.file("u.fld"))).output.find("uint16 (16 bits"),
              std::string::npos);
}

TEST(Cli, NoOutputReplacesAnInputOrAnotherOutput) {
    TempDir dir;
    for (const char* f : {"brainsmall.dat", "brainsmall.raw"})
        std::filesystem::copy_file(test::source_path(std::string("data/") + f), dir.file(f));
    const std::string in = quoted(dir.file("brainsmall.dat"));
    const std::string raw = test::read_text(dir.file("brainsmall.raw"));
    const auto refused = [&](const std::string& args, const std::string& field) {
        const test::RunResult r = run_vvis(args);
        EXPECT_EQ(r.status, 2) << args << "\n" << r.output;
        EXPECT_NE(r.output.find(field), std::string::npos) << args << "\n" << r.output;
    };
    const std::string png = " -o " + quoted(dir.file("a.png")) + " --size 8x8";
    refused("render " + in + png + " --stats " + quoted(dir.file("brainsmall.raw")), "--stats");
    refused("render " + in + png + " --stats " + quoted(dir.file("a.png")), "--stats");
    // Another name of an input (a ./ path), and of an output that does not exist yet.
    refused("render " + in + png + " --stats " + quoted(dir.path() + "/./brainsmall.dat"),
            "--stats");
    refused("tf suggest " + in + " --write-tf " + quoted(dir.file("brainsmall.raw")), "--write-tf");
    refused("histogram " + in + " -o " + quoted(dir.file("h.csv")) + " --csv " +
                quoted(dir.path() + "/./h.csv"),
            "--csv");
    EXPECT_EQ(test::read_text(dir.file("brainsmall.raw")), raw) << "the voxels stay as they were";
    EXPECT_EQ(run_vvis("render " + in + png + " --stats " + quoted(dir.file("s.json"))).status, 0);
}

}  // namespace
}  // namespace vvis
