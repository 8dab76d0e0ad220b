// Foundation bench: reading speed (MB/s) of every writable format and gradient time on 1
// and 2 threads, for a 256^3 uint16 Marschner-Lobb volume (128 MiB of voxels).
//
//   build/bench_io [--size N] [--runs R] [--dir DIR] [--csv FILE]
//
// Files are written once into DIR (default: a fresh folder under /tmp) and read R times
// each; the reads hit the page cache, so the figures are decoding speed, not disk speed.
// Medians of R runs; the thread comparison runs both counts in the same process.
#include <tbb/global_control.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <functional>
#include <string>
#include <vector>

#include "bench_util.h"
#include "core/generators.h"
#include "core/gradient.h"
#include "core/progress.h"
#include "core/volume_io.h"

namespace {

using vvis::bench::median_ms;

}  // namespace

int main(int argc, char** argv) {
    int size = 256, runs = 5;
    std::string dir, csv_path;
    for (int i = 1; i < argc; ++i) {
        const std::string a = argv[i];
        const bool has_value = i + 1 < argc;
        if (a == "--size" && has_value)
            size = vvis::bench::parse_int(argv[++i], "--size");
        else if (a == "--runs" && has_value)
            runs = vvis::bench::parse_int(argv[++i], "--runs");
        else if (a == "--dir" && has_value)
            dir = argv[++i];
        else if (a == "--csv" && has_value)
            csv_path = argv[++i];
        else {
            std::fprintf(stderr, "usage: %s [--size N] [--runs R] [--dir DIR] [--csv FILE]\n",
                         argv[0]);
            return 2;
        }
    }
    if (size < 8 || runs < 1) {
        std::fprintf(stderr, "bench_io: --size must be >= 8 and --runs >= 1\n");
        return 2;
    }
    vvis::set_progress_enabled(false);
    bool own_dir = false;
    if (dir.empty()) {
        char tmpl[] = "/tmp/vvis-bench-io-XXXXXX";
        if (!::mkdtemp(tmpl)) return 1;
        dir = tmpl;
        own_dir = true;
    }
    std::fprintf(stderr, "bench_io: generating %d^3 uint16 Marschner-Lobb volume\n", size);
    const vvis::Volume vol = vvis::make_marschner_lobb(size, vvis::VoxelType::UInt16);
    const double mb = double(vol.byte_count()) / 1e6;

    struct Case {
        const char* name;
        std::string file;
        bool gzip;
    };
    const std::vector<Case> cases = {
        {"dat+raw", "v.dat", false},    {"nrrd raw", "v.nrrd", false},
        {"nrrd gzip", "vz.nrrd", true}, {"nhdr+raw", "v.nhdr", false},
        {"nifti", "v.nii", false},      {"nifti gzip", "v.nii.gz", false},
        {"metaimage", "v.mhd", false},  {"raw", "v.raw", false},
    };
    FILE* csv = csv_path.empty() ? nullptr : std::fopen(csv_path.c_str(), "w");
    if (csv) std::fprintf(csv, "case,threads,median_ms,mb_per_s,megabytes\n");
    std::printf("| case | threads | median ms | MB/s |\n|---|---|---|---|\n");
    for (size_t c = 0; c < cases.size(); ++c) {
        const Case& k = cases[c];
        std::fprintf(stderr, "bench_io: [%zu/%zu] %s\n", c + 1, cases.size(), k.name);
        const std::string path = dir + "/" + k.file;
        vvis::WriteOptions w;
        w.gzip = k.gzip;
        const double write_ms = median_ms(1, [&] { vvis::write_volume(vol, path, w); });
        vvis::ReadOptions r;
        if (std::string(k.name) == "raw")
            r.raw_description = std::to_string(size) + "x" + std::to_string(size) + "x" +
                                std::to_string(size) + ":uint16:little";
        const double ms = median_ms(runs, [&] {
            const vvis::Volume back = vvis::read_volume(path, r);
            if (back.byte_count() != vol.byte_count()) std::abort();
        });
        std::printf("| read %s (write %.0f ms) | all | %.1f | %.0f |\n", k.name, write_ms, ms,
                    mb / (ms / 1000));
        if (csv)
            std::fprintf(csv, "read %s,all,%.3f,%.1f,%.1f\n", k.name, ms, mb / (ms / 1000), mb);
    }
    for (vvis::GradientFilter filter :
         {vvis::GradientFilter::Central, vvis::GradientFilter::FourthOrder})
        for (int threads : {1, 2}) {
            const std::string what = std::string("gradients ") + vvis::gradient_filter_name(filter);
            std::fprintf(stderr, "bench_io: %s on %d thread(s)\n", what.c_str(), threads);
            tbb::global_control limit(tbb::global_control::max_allowed_parallelism,
                                      size_t(threads));
            const double ms = median_ms(runs, [&] {
                const vvis::GradientField g = vvis::compute_gradients(vol, filter);
                if (g.count() != size_t(vol.voxel_count())) std::abort();
            });
            std::printf("| %s | %d | %.1f | %.0f |\n", what.c_str(), threads, ms, mb / (ms / 1000));
            if (csv)
                std::fprintf(csv, "%s,%d,%.3f,%.1f,%.1f\n", what.c_str(), threads, ms,
                             mb / (ms / 1000), mb);
        }
    if (csv) std::fclose(csv);
    if (own_dir) {
        const std::string cmd = "rm -rf '" + dir + "'";
        if (std::system(cmd.c_str()) != 0)
            std::fprintf(stderr, "bench_io: cannot remove %s\n", dir.c_str());
    }
    return 0;
}
