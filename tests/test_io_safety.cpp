// Output safety and data-file naming across the formats with detached data (.mhd, .nhdr,
// .dat): an existing data file the user made is never replaced by a header's writer, a
// write-protected output is refused, a header naming itself as its data is refused, and a
// '%' in a file name is a name, not a pattern. Also: non-finite float voxels are density 0
// everywhere (the density map, the gradients' density_of and the histograms alike), and
// geometry a reader does not keep as given is reported as a warning note.
#include <gtest/gtest.h>
#include <sys/stat.h>
#include <sys/wait.h>
#include <unistd.h>

#include <cmath>
#include <limits>
#include <string>
#include <vector>

#include "core/error.h"
#include "core/gradient.h"
#include "core/histogram.h"
#include "core/volume.h"
#include "core/volume_io.h"
#include "test_util.h"

namespace vvis {
namespace {

using test::expect_input_error;
using test::expect_same_volume;
using test::pattern_volume;
using test::TempDir;

struct Detached {
    const char* header;  // output name
    const char* data;    // the data file its writer makes beside it
    const char* field;   // the header's field naming it
};
constexpr Detached kDetached[] = {{"scan.mhd", "scan.raw", "ElementDataFile"},
                                  {"scan.nhdr", "scan.raw", "data file"},
                                  {"scan.dat", "scan.raw", "ObjectFileName"}};

TEST(OutputSafety, HeaderWriterKeepsAnExistingDataFileTheUserMade) {
    for (const Detached& d : kDetached) {
        SCOPED_TRACE(d.header);
        TempDir dir;
        const std::vector<uint8_t> mine(1000, 7);  // a headerless scan, the only copy
        test::write_binary(dir.file(d.data), mine.data(), mine.size());
        expect_input_error(
            [&] { write_volume(pattern_volume(VoxelType::UInt8), dir.file(d.header)); },
            dir.file(d.data), d.field);
        EXPECT_EQ(test::read_binary(dir.file(d.data)), mine);
        EXPECT_FALSE(std::ifstream(dir.file(d.header)).good());
    }
}

TEST(OutputSafety, HeaderWriterReplacesItsOwnEarlierOutput) {
    for (const Detached& d : kDetached) {
        SCOPED_TRACE(d.header);
        TempDir dir;
        write_volume(pattern_volume(VoxelType::UInt8, {4, 4, 4}), dir.file(d.header));
        const Volume second = pattern_volume(VoxelType::UInt8, {5, 3, 2});
        write_volume(second, dir.file(d.header));  // header and data replaced together
        expect_same_volume(read_volume(dir.file(d.header)), second);
    }
}

TEST(OutputSafety, AnotherHeadersDataFileIsNotReplaced) {
    TempDir dir;
    const Volume first = pattern_volume(VoxelType::UInt8, {4, 4, 4});
    write_volume(first, dir.file("a.nhdr"));  // a.nhdr + a.raw
    expect_input_error([&] { write_volume(pattern_volume(VoxelType::Int16), dir.file("a.mhd")); },
                       dir.file("a.raw"), "ElementDataFile");
    expect_same_volume(read_volume(dir.file("a.nhdr")), first);
}

// Writes path as the user `nobody` when this process is root (CI), else as this user; 0 on
// success, 2 on an InputError, 1 otherwise.
int write_as_unprivileged(const Volume& v, const std::string& path) {
    const pid_t pid = ::fork();
    if (pid == 0) {
        if (::geteuid() == 0 && (::setgid(65534) != 0 || ::setuid(65534) != 0)) ::_exit(3);
        try {
            write_volume(v, path);
            ::_exit(0);
        } catch (const InputError&) {
            ::_exit(2);
        } catch (...) {
            ::_exit(1);
        }
    }
    int status = 0;
    ::waitpid(pid, &status, 0);
    return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(OutputSafety, WriteProtectedOutputIsRefused) {
    TempDir dir;
    ASSERT_EQ(::chmod(dir.path().c_str(), 0777), 0);  // the folder writable for `nobody`
    const std::string path = dir.file("keep.nrrd");
    const Volume kept = pattern_volume(VoxelType::UInt8, {4, 4, 4});
    write_volume(kept, path);
    ASSERT_EQ(::chmod(path.c_str(), 0444), 0);
    EXPECT_EQ(write_as_unprivileged(pattern_volume(VoxelType::UInt8, {2, 2, 2}), path), 2);
    expect_same_volume(read_volume(path), kept);
    // The same folder takes a new name, so the refusal is the protection, not the folder.
    EXPECT_EQ(write_as_unprivileged(kept, dir.file("new.nrrd")), 0);
}

TEST(OutputSafety, ASymlinkedOutputIsWrittenWhereItPoints) {
    TempDir dir;
    ASSERT_EQ(::mkdir(dir.file("store").c_str(), 0755), 0);
    const Volume first = pattern_volume(VoxelType::UInt8, {4, 4, 4});
    write_volume(first, dir.file("store/real.nrrd"));
    ASSERT_EQ(::symlink("store/real.nrrd", dir.file("link.nrrd").c_str()), 0);
    const Volume second = pattern_volume(VoxelType::Int16, {3, 2, 2});
    write_volume(second, dir.file("link.nrrd"));
    struct stat st;
    ASSERT_EQ(::lstat(dir.file("link.nrrd").c_str(), &st), 0);
    EXPECT_TRUE(S_ISLNK(st.st_mode));  // the link stays a link
    expect_same_volume(read_volume(dir.file("store/real.nrrd")), second);
}

TEST(BadHeader, DataFileNamingTheHeaderItselfIsRefused) {
    TempDir dir;
    test::write_text(dir.file("self.dat"),
                     "ObjectFileName: self.dat\nResolution: 4 4 4\nSliceThickness: 1 1 1\n"
                     "Format: UCHAR\n");
    expect_input_error([&] { read_volume(dir.file("self.dat")); }, "self.dat", "ObjectFileName");
    test::write_text(dir.file("self.mhd"),
                     "ObjectType = Image\nNDims = 3\nDimSize = 2 2 2\nElementType = MET_UCHAR\n"
                     "ElementDataFile = self.mhd\n");
    expect_input_error([&] { read_volume(dir.file("self.mhd")); }, "self.mhd", "ElementDataFile");
    test::write_text(dir.file("self.nhdr"),
                     "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                     "data file: ./self.nhdr\n");
    expect_input_error([&] { read_volume(dir.file("self.nhdr")); }, "self.nhdr", "data file");
}

TEST(DataFileNames, PercentInANameIsANameNotAPattern) {
    for (const char* name : {"pc%d.nhdr", "pc%03d.mhd"}) {
        SCOPED_TRACE(name);
        TempDir dir;
        const Volume v = pattern_volume(VoxelType::UInt16, {3, 4, 5});
        write_volume(v, dir.file(name));
        expect_same_volume(read_volume(dir.file(name)), v);
    }
    // A real pattern ("FORMAT MIN MAX STEP") is still refused with its field named.
    TempDir dir;
    test::write_text(dir.file("p.nhdr"),
                     "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 2 2 2\nencoding: raw\n"
                     "data file: s%03d.raw 1 2 1\n");
    expect_input_error([&] { read_volume(dir.file("p.nhdr")); }, "p.nhdr", "data file");
}

bool has_warning(const Volume& v, const std::string& key, const std::string& text) {
    for (const VolumeNote& n : v.notes)
        if (n.warning && n.key == key && n.text.find(text) != std::string::npos) return true;
    return false;
}

TEST(GeometryNotes, SpacingAndOrientationNotKeptAsGivenAreWarnings) {
    TempDir dir;
    const std::string voxels(64, '\0');
    // A 4^3 uint8 NRRD with the given geometry lines, read back.
    const auto nrrd = [&](const std::string& name, const std::string& geometry) {
        test::write_text(dir.file(name), "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 4 4 4\n" +
                                             geometry + "encoding: raw\n\n" + voxels);
        return read_volume(dir.file(name));
    };
    const Volume n = nrrd("s.nrrd", "spacings: nan -2 1\n");
    EXPECT_EQ(n.spacing().x, 1.0);
    EXPECT_EQ(n.spacing().y, 2.0);
    EXPECT_TRUE(has_warning(n, "spacing", "axis 0: spacing nan"));
    EXPECT_TRUE(has_warning(n, "spacing", "axis 1: spacing -2 flips the axis"));
    const Volume o = nrrd("o.nrrd",
                          "space: 3D-right-handed\n"
                          "space directions: (0.6,0.8,0) (0,0,1) (0,2,0)\n");
    EXPECT_DOUBLE_EQ(o.spacing().x, 1.0);
    EXPECT_TRUE(has_warning(o, "orientation", "are not the axes in order"));
    const Volume axes = nrrd("axes.nrrd",
                             "space: 3D-right-handed\n"
                             "space directions: (0.5,0,0) (0,0.5,0) (0,0,2)\n");
    EXPECT_EQ(axes.spacing().z, 2.0);
    EXPECT_TRUE(axes.notes.empty());
    test::write_text(dir.file("m.mhd"),
                     "ObjectType = Image\nNDims = 3\nDimSize = 4 4 4\nElementType = MET_UCHAR\n"
                     "TransformMatrix = 0 1 0 1 0 0 0 0 1\nElementDataFile = LOCAL\n" +
                         voxels);
    EXPECT_TRUE(has_warning(read_volume(dir.file("m.mhd")), "orientation", "TransformMatrix"));
    // The plain headers vvis writes carry no such note.
    write_volume(pattern_volume(VoxelType::UInt8), dir.file("plain.nrrd"));
    write_volume(pattern_volume(VoxelType::UInt8), dir.file("plain.mha"));
    write_volume(pattern_volume(VoxelType::UInt8), dir.file("plain.nii"));
    for (const char* name : {"plain.nrrd", "plain.mha", "plain.nii"})
        EXPECT_TRUE(read_volume(dir.file(name)).notes.empty()) << name;
}

TEST(GeometryNotes, BytesBeyondTheVoxelsAreAWarning) {
    TempDir dir;
    test::write_text(dir.file("big.raw"), std::string(1000, '\0'));
    test::write_text(dir.file("big.dat"), "ObjectFileName: big.raw\nResolution: 8 8 8\n");
    EXPECT_TRUE(has_warning(read_volume(dir.file("big.dat")), "data size", "the last 488"));
    test::write_text(dir.file("big.mhd"),
                     "ObjectType = Image\nNDims = 3\nDimSize = 8 8 8\nElementType = MET_UCHAR\n"
                     "ElementDataFile = big.raw\n");
    EXPECT_TRUE(has_warning(read_volume(dir.file("big.mhd")), "data size", "the last 488"));
    test::write_text(dir.file("big.nhdr"),
                     "NRRD0004\ntype: uint8\ndimension: 3\nsizes: 8 8 8\nencoding: raw\n"
                     "data file: big.raw\n");
    EXPECT_TRUE(has_warning(read_volume(dir.file("big.nhdr")), "data size", "the last 488"));
    test::write_text(dir.file("exact.raw"), std::string(512, '\0'));
    test::write_text(dir.file("exact.dat"), "ObjectFileName: exact.raw\nResolution: 8 8 8\n");
    EXPECT_TRUE(read_volume(dir.file("exact.dat")).notes.empty());
}

TEST(NonFiniteVoxels, AreDensityZeroInEveryPath) {
    const float inf = std::numeric_limits<float>::infinity();
    Volume v({4, 2, 2}, VoxelType::Float32);
    float* p = v.voxels<float>();
    for (int64_t i = 0; i < v.voxel_count(); ++i) p[i] = 0.5f;
    p[0] = inf, p[1] = -inf, p[2] = std::nanf(""), p[3] = 1.0f, p[4] = 0.0f;
    v.update_value_range();
    EXPECT_EQ(v.nan_count(), 3);
    for (size_t i = 0; i < 3; ++i) {
        EXPECT_EQ(v.density(i), 0.0f) << i;
        EXPECT_EQ(density_of(p[i], v.density_scale(), v.density_offset()), 0.0) << i;
    }
    EXPECT_EQ(v.density(3), 1.0f);
    // The 1D histogram: the three non-finite voxels and the one 0 in bin 0, the 1 alone in the
    // last bin.
    const Histogram1D h = compute_histogram(v, 256);
    EXPECT_EQ(h.counts.front(), 4);
    EXPECT_EQ(h.counts.back(), 1);
}

}  // namespace
}  // namespace vvis
