// Atomic saves (issue 9, DESIGN section 7): a child process saves a large transfer
// function, the viewer's preferences, or converts a large volume, in a loop, and is killed with
// SIGKILL at a random moment, many times. Each time the file under the final name must be one
// complete earlier version, byte for byte, and no partial file may carry the final name. Temporary
// files
// ("NAME.tmp-PID-N") may be left behind by a kill; they never have the final name, the tests
// count them (they are how we know the kills landed in the middle of saves), and the next
// successful save removes them.
#include <dirent.h>
#include <gtest/gtest.h>
#include <signal.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <cstring>
#include <functional>
#include <random>
#include <string>
#include <thread>
#include <vector>

#include "app/preferences.h"
#include "classify/tf_xml.h"
#include "core/io/io_util.h"
#include "core/volume_io.h"
#include "test_util.h"

namespace vvis {
namespace {

using Clock = std::chrono::steady_clock;

// Names in dir other than keep.
std::vector<std::string> other_files(const std::string& dir, const std::vector<std::string>& keep) {
    std::vector<std::string> out;
    DIR* d = ::opendir(dir.c_str());
    if (!d) return out;
    while (const dirent* e = ::readdir(d)) {
        const std::string n = e->d_name;
        if (n == "." || n == "..") continue;
        if (std::find(keep.begin(), keep.end(), n) == keep.end()) out.push_back(n);
    }
    ::closedir(d);
    return out;
}

struct KillStats {
    int kills = 0;
    int stale_temporaries = 0;  // kills that left a temporary file: a save was cut short
};

// Forks `rounds` children that each run save(k) for k = 1, 2, ... until killed after a
// random delay in [0, 2 * save_seconds); after each kill check() must accept the final
// files. Saves alternate between two versions (odd and even k), so "the previous file" is
// always complete and one of the two.
KillStats kill_while_saving(int rounds, double save_seconds, const std::string& dir,
                            const std::vector<std::string>& finals,
                            const std::function<void(int)>& save,
                            const std::function<void()>& check) {
    std::mt19937 rng(12345);
    std::uniform_real_distribution<double> delay(0.0, 2.0 * save_seconds);
    KillStats stats;
    for (int round = 0; round < rounds; ++round) {
        const pid_t pid = ::fork();
        if (pid < 0) {
            ADD_FAILURE() << "fork failed";
            return stats;
        }
        if (pid == 0) {
            try {
                for (int k = 1;; ++k) save(k);
            } catch (...) {
                ::_exit(3);
            }
        }
        const std::string mine = ".tmp-" + std::to_string(pid) + "-";
        if (round % 2 == 0) {
            // At a random moment: often while the data is still being prepared.
            std::this_thread::sleep_for(std::chrono::duration<double>(delay(rng)));
        } else {
            // As soon as the child's temporary file appears (then up to 1 ms more): inside
            // the write, or just after the rename.
            const Clock::time_point give_up = Clock::now() + std::chrono::seconds(20);
            bool seen = false;
            while (!seen && Clock::now() < give_up) {
                for (const std::string& n : other_files(dir, finals))
                    seen = seen || n.find(mine) != std::string::npos;
            }
            std::this_thread::sleep_for(
                std::chrono::duration<double>(delay(rng) / save_seconds * 0.0005));
        }
        ::kill(pid, SIGKILL);
        int status = 0;
        ::waitpid(pid, &status, 0);
        EXPECT_TRUE(WIFSIGNALED(status)) << "the saving child stopped by itself, status " << status;
        ++stats.kills;
        check();
        if (::testing::Test::HasFailure()) return stats;
        // Anything else in the folder is a temporary, never a final name; one carrying the
        // child's PID means the kill cut a save short. They stay: the next successful save
        // removes them (checked at the end of each test).
        bool cut_short = false;
        for (const std::string& n : other_files(dir, finals)) {
            EXPECT_NE(n.find(".tmp-"), std::string::npos) << "unexpected file " << n;
            cut_short = cut_short || n.find(mine) != std::string::npos;
        }
        stats.stale_temporaries += cut_short;
    }
    return stats;
}

TransferFunction big_tf(int version) {
    TransferFunction tf;
    for (int i = 0; i < 8000; ++i) {
        TfItem item;
        item.description = "item " + std::to_string(i) + " of version " + std::to_string(version);
        BoxItem b;
        b.density = {double(i % 100) / 100, double(i % 100) / 100 + 0.01};
        b.absorptivity = 0.5 + version;
        item.shape = b;
        tf.items.push_back(item);
    }
    return tf;
}

TEST(AtomicSave, TransferFunctionSurvivesSigkillMidSave) {
    test::TempDir dir;
    const std::string path = dir.file("big.xml");
    const TransferFunction tfs[2] = {big_tf(0), big_tf(1)};
    const std::string xml[2] = {transfer_function_to_xml(tfs[0]), transfer_function_to_xml(tfs[1])};
    ASSERT_NE(xml[0], xml[1]);
    save_transfer_function(tfs[0], path);
    const Clock::time_point t0 = Clock::now();
    save_transfer_function(tfs[1], path);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();

    const KillStats s = kill_while_saving(
        30, seconds, dir.path(), {"big.xml"},
        [&](int k) { save_transfer_function(tfs[k % 2], path); },
        [&] {
            const std::vector<uint8_t> b = test::read_binary(path);
            const std::string got(b.begin(), b.end());
            EXPECT_TRUE(got == xml[0] || got == xml[1])
                << "big.xml is not a complete earlier version (" << got.size() << " bytes)";
            EXPECT_NO_THROW(load_transfer_function(path));
        });
    std::printf(
        "[ atomic   ] TF of %zu bytes, one save %.1f ms: %d kills, %d mid-save "
        "(left a temporary)\n",
        xml[0].size(), seconds * 1e3, s.kills, s.stale_temporaries);
    EXPECT_EQ(s.kills, 30);
    save_transfer_function(tfs[0], path);
    EXPECT_EQ(other_files(dir.path(), {"big.xml"}), std::vector<std::string>())
        << "a save leaves the stale temporaries of killed saves behind";
    EXPECT_GT(s.stale_temporaries, 0) << "no kill landed inside a save; the test saw nothing";
}

// The viewer's preferences (~/.vis.conf) are a few hundred bytes: a save takes well under a
// millisecond, most of it the fsync, so most kills land between saves; the rounds that wait
// for the child's temporary to appear kill inside one.
TEST(AtomicSave, PreferencesSurviveSigkillMidSave) {
    test::TempDir dir;
    const std::string path = dir.file("vis.conf");
    app::Preferences prefs[2];
    prefs[1].step = 0.125;
    prefs[1].renderer = "shearwarp";
    prefs[1].brightness = 90;
    const std::string text[2] = {app::preferences_to_text(prefs[0]),
                                 app::preferences_to_text(prefs[1])};
    app::save_preferences(prefs[0], path);
    const Clock::time_point t0 = Clock::now();
    app::save_preferences(prefs[1], path);
    const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
    const KillStats s = kill_while_saving(
        40, seconds, dir.path(), {"vis.conf"},
        [&](int k) { app::save_preferences(prefs[k % 2], path); },
        [&] {
            const std::vector<uint8_t> b = test::read_binary(path);
            const std::string got(b.begin(), b.end());
            EXPECT_TRUE(got == text[0] || got == text[1])
                << "vis.conf is not a complete earlier version (" << got.size() << " bytes)";
            std::vector<std::string> warnings;
            app::load_preferences(path, &warnings);
            EXPECT_TRUE(warnings.empty()) << warnings.front();
        });
    std::printf("[ atomic   ] preferences of %zu bytes, one save %.3f ms: %d kills, %d mid-save\n",
                text[0].size(), seconds * 1e3, s.kills, s.stale_temporaries);
    EXPECT_EQ(s.kills, 40);
    app::save_preferences(prefs[0], path);
    EXPECT_EQ(other_files(dir.path(), {"vis.conf"}), std::vector<std::string>());
    EXPECT_GT(s.stale_temporaries, 0) << "no kill landed inside a save; the test saw nothing";
}

Volume big_volume(int version) {
    Volume v({128, 128, 64}, VoxelType::UInt16);
    uint16_t* p = v.voxels<uint16_t>();
    for (int64_t i = 0; i < v.voxel_count(); ++i)
        p[i] = uint16_t((i * 7 + version * 1000) % 30000);  // fits AVS short
    v.update_value_range();
    return v;
}

// A converted volume in each format the writers make: one file, or a header and its data
// file (.dat, .nhdr, .mhd), each of which must be a complete earlier version.
TEST(AtomicSave, ConvertedVolumeSurvivesSigkillMidSave) {
    const std::vector<std::vector<std::string>> outputs = {{"out.nrrd"},
                                                           {"out.nii"},
                                                           {"out.mha"},
                                                           {"out.fld"},
                                                           {"out.dat", "out.raw"},
                                                           {"out.nhdr", "out.raw"},
                                                           {"out.mhd", "out.raw"}};
    for (const std::vector<std::string>& names : outputs) {
        SCOPED_TRACE(names[0]);
        test::TempDir dir;
        const std::string path = dir.file(names[0]);
        const Volume versions[2] = {big_volume(0), big_volume(1)};
        std::vector<std::vector<uint8_t>> bytes[2];
        for (int k = 0; k < 2; ++k) {
            write_volume(versions[k], path);
            for (const std::string& n : names) bytes[k].push_back(test::read_binary(dir.file(n)));
        }
        ASSERT_NE(bytes[0].back(), bytes[1].back());
        const Clock::time_point t0 = Clock::now();
        write_volume(versions[1], path);
        const double seconds = std::chrono::duration<double>(Clock::now() - t0).count();
        const KillStats s = kill_while_saving(
            16, seconds, dir.path(), names, [&](int k) { write_volume(versions[k % 2], path); },
            [&] {
                for (size_t f = 0; f < names.size(); ++f) {
                    const std::vector<uint8_t> got = test::read_binary(dir.file(names[f]));
                    EXPECT_TRUE(got == bytes[0][f] || got == bytes[1][f])
                        << names[f] << " is not a complete earlier version (" << got.size()
                        << " bytes)";
                }
                EXPECT_NO_THROW(read_volume(path));
            });
        std::printf("[ atomic   ] %s of %zu bytes, one save %.1f ms: %d kills, %d mid-save\n",
                    names[0].c_str(), bytes[0].back().size(), seconds * 1e3, s.kills,
                    s.stale_temporaries);
        EXPECT_EQ(s.kills, 16);
        write_volume(versions[0], path);
        EXPECT_EQ(other_files(dir.path(), names), std::vector<std::string>());
    }
}

}  // namespace
}  // namespace vvis
