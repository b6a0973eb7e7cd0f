// Checkpoints (src/io/Checkpoint.hpp): a damaged checkpoint.txt is never resumed. Any changed
// byte fails the checksum; a file with a correct checksum but values no run of these disks has
// is refused where it is loaded, naming the file and the field; a round trip is bit for bit.

#include "Support.hpp"

#include "io/Checkpoint.hpp"
#include "protocols/Preparation.hpp"
#include "protocols/ShearRun.hpp"

#include <bit>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>
#include <numbers>

namespace granshear::test {
namespace {

namespace fs = std::filesystem;

/// A run of 24 disks (12 bulk, walled) stopped after 30 steps: a small real checkpoint.
const fs::path& stoppedRun() {
    static const fs::path dir = [] {
        const fs::path d = fs::temp_directory_path() / "granshear_checkpoint_run";
        fs::remove_all(d);
        const Scene sc = parseScene("[packing]\nN0 = 12\nseed = 3\n[run]\nstrain = 0.01\n"
                                    "sample_every = 5\ndump_every = 10\nprogress = false\n",
                                    "t");
        const RunReport r = runScene(sc, preparePacking(sc), d.string(), RunControl{30});
        EXPECT_TRUE(r.interrupted);
        return d;
    }();
    return dir;
}

/// The checkpoint's bytes without their checksum line.
std::string body() {
    const std::string bytes = readFile(stoppedRun() / "checkpoint.txt");
    return bytes.substr(0, bytes.rfind("checksum xxh3-64 "));
}

/// `text` with the entry "<kind> <name> <count>" and its values replaced by `entry`.
std::string withEntry(const std::string& text, const std::string& kindName,
                      const std::string& entry) {
    const std::size_t start = text.find("\n" + kindName + " ") + 1;
    EXPECT_NE(start, 0u) << kindName;
    std::size_t end = text.find('\n', start) + 1;
    const long count = std::stol(text.substr(start + kindName.size() + 1));
    if (kindName.rfind("text ", 0) == 0) // a text's count is of bytes, then a newline
        end += static_cast<std::size_t>(count) + 1;
    else
        for (long k = 0; k < count; ++k) end = text.find('\n', end) + 1;
    return text.substr(0, start) + entry + text.substr(end);
}

/// Resumes a copy of the stopped run whose checkpoint is `bytes`: the refusal's message.
std::string resumeRefusal(const std::string& bytes) {
    const fs::path dir = fs::temp_directory_path() / "granshear_checkpoint_case";
    fs::remove_all(dir);
    fs::copy(stoppedRun(), dir);
    writeFile(dir / "checkpoint.txt", bytes);
    try {
        resumeRun(dir.string());
    } catch (const std::invalid_argument& e) {
        return e.what();
    }
    ADD_FAILURE() << "resumed";
    return "";
}

TEST(Checkpoint, EverySingleByteChangeIsRefusedOnReadNamingTheFile) {
    const std::string good = readFile(stoppedRun() / "checkpoint.txt");
    ASSERT_GT(good.size(), 4000u);
    const fs::path path = fs::temp_directory_path() / "granshear_flipped_checkpoint.txt";
    EXPECT_NO_THROW(Checkpoint::read((stoppedRun() / "checkpoint.txt").string()));
    long refused = 0;
    for (std::size_t k = 0; k < good.size(); ++k) {
        std::string bad = good;
        // The flipped bits vary with the position: a digit becomes another digit or a letter,
        // a newline another control character, a letter its other case.
        bad[k] = static_cast<char>(bad[k] ^ (1 << (k % 7)));
        // Every position parsed from memory, every 23rd also written and read from a file.
        const bool onDisk = k % 23 == 0;
        if (onDisk) writeFile(path, bad);
        try {
            onDisk ? Checkpoint::read(path.string()) : Checkpoint::parse(bad, path.string());
            ADD_FAILURE() << "byte " << k << " changed and read";
        } catch (const std::invalid_argument& e) {
            EXPECT_EQ(std::string(e.what()),
                      path.string() + ": checksum mismatch (file altered or truncated)");
            ++refused;
        }
    }
    EXPECT_EQ(refused, static_cast<long>(good.size()));
    for (std::size_t cut : {std::size_t{0}, std::size_t{1}, good.size() / 2, good.size() - 1}) {
        writeFile(path, good.substr(0, cut));
        EXPECT_THROW(Checkpoint::read(path.string()), std::invalid_argument) << cut;
    }
    // Resuming refuses it before anything is touched.
    std::string bad = good;
    bad[good.size() / 3] ^= 4;
    const std::string msg = resumeRefusal(bad);
    EXPECT_NE(msg.find("checkpoint.txt: checksum mismatch"), std::string::npos) << msg;
}

TEST(Checkpoint, AnOlderVersionIsRefusedNamingItsVersion) {
    std::string v2 = body();
    v2.replace(0, v2.find('\n'), "granshear-checkpoint 2");
    try {
        Checkpoint::parse(v2, "old.txt");
        ADD_FAILURE() << "read a version 2 checkpoint";
    } catch (const std::invalid_argument& e) {
        EXPECT_NE(std::string(e.what()).find("old.txt: checkpoint version '2'"), std::string::npos)
            << e.what();
    }
}

TEST(Checkpoint, ACorrectChecksumOverBadFieldsIsStillRefusedNamingTheField) {
    const std::string b = body();
    struct Case {
        const char* entry;  // the entry replaced
        std::string by;     // its replacement
        const char* expect; // in the message, after the file name
    };
    const Case cases[] = {
        // The syntax: whole numbers, counts that fit, unique names, nothing after "end".
        {"integers vv.steps", "integers vv.steps 1\nnan\n", "vv.steps[0] = 'nan' is not an"},
        {"integers vv.steps", "integers vv.steps 1\n1e3\n", "vv.steps[0] = '1e3' is not an"},
        {"numbers x0", "numbers x0 1\nnan\n", "x0[0] = 'nan' must be finite"},
        {"numbers x0", "numbers x0 1\ninf\n", "x0[0] = 'inf' must be finite"},
        {"numbers x0", "numbers x0 1\n1.5x\n", "x0[0] = '1.5x' is not a number"},
        {"numbers x0", "numbers x0 1\n 1.5\n", "x0[0] = ' 1.5' is not a number"},
        {"numbers state.x", "numbers state.x -3\n", "state.x count = -3 is out of range"},
        {"numbers state.x", "numbers state.x 99999999999999\n", "state.x count = 99999999999999"},
        {"numbers state.x", "numbers state.x 1e9\n", "state.x count = '1e9' is not an integer"},
        {"text packing", "text packing 999999999\n", "packing count = 999999999 is out of range"},
        {"numbers x0", "numbers x0 1\n0\nnumbers x0 1\n0\n", "x0: a second entry"},
        {"numbers x0", "numbers x0 1\n0\nintegers x0 1\n0\n", "x0: a second entry"},
        {"numbers x0", "numbers x0 1 junk\n0\n", "is not an entry"},
        {"numbers x0", "numbers x[0] 1\n0\n", "entry name 'x[0]'"},
        {"numbers x0", "floats x0 1\n0\n", "unknown entry kind 'floats'"},
        // The values: what the run loads must describe its disks.
        {"integers vv.steps", "integers vv.steps 1\n-5\n", "vv.steps: value 1 is -5, allowed >= 0"},
        {"integers vv.steps", "integers vv.steps 1\n9223372036854775807\n", "vv.steps: 92233"},
        {"numbers state.mass", "numbers state.mass 2\n1\n1\n", "state.mass: 2 values where 24"},
        {"integers state.id", "integers state.id 0\n", "state.id: 0 values where 24"},
        {"numbers vv.fx", "numbers vv.fx 0\n", "vv.fx: 0 values where 24"},
        {"numbers engine", "numbers engine 3\n0\n0\n0\n", "engine: engine 'cells'"},
        {"numbers x0", "", "x0: missing (as numbers)"},
        {"numbers x0", "integers x0 1\n0\n", "x0: missing (as numbers)"},
        {"integers timeseries.bytes", "integers timeseries.bytes 1\n-1\n",
         "timeseries.bytes: value 1 is -1, allowed >= 0"},
        {"integers timeseries.bytes", "integers timeseries.bytes 1\n99999999\n",
         "timeseries.bytes: 99999999 is beyond the"},
        {"integers dump.bytes", "integers dump.bytes 1\n99999999\n", "dump.bytes: 99999999 is"},
        {"integers info.seed", "integers info.seed 2\n1\n2\n", "info.seed: holds more than one"},
        {"numbers box", "numbers box 2\n5\n5\n", "box: not Lx Ly periodicY"},
        {"numbers box", "numbers box 3\n0\n5\n0\n", "box: not Lx Ly periodicY"},
        {"numbers box", "numbers box 3\n5\n-5\n0\n", "box: not Lx Ly periodicY"},
        {"numbers box", "numbers box 3\n5\n5\n0.5\n", "box: not Lx Ly periodicY"},
        {"numbers mean.sigma", "numbers mean.sigma 3\n1e300\n0\n0\n", "mean.sigma: not a saved"},
        {"numbers profiles", "numbers profiles 1\n0\n", "profiles: not a sample count"},
        {"numbers stop", "numbers stop 1\n0\n", "stop: stop criterion: odd number"},
        {"text packing", "text packing 2\n[]\n", "packing: is not a JSON object"},
        {"text packing", "text packing 1\n{\n", "packing: is not a JSON object"},
    };
    for (const Case& c : cases) {
        const std::string msg = resumeRefusal(Checkpoint::sealed(withEntry(b, c.entry, c.by)));
        EXPECT_NE(msg.find("checkpoint.txt:"), std::string::npos) << c.by << ": " << msg;
        EXPECT_NE(msg.find(c.expect), std::string::npos) << c.by << ": " << msg;
    }
    // One value of an array, changed in place.
    const auto oneValue = [&](const char* entry, const std::string& value) {
        const std::size_t header = b.find(std::string("\n") + entry + " ") + 1;
        const std::size_t first = b.find('\n', header) + 1;
        std::string changed = b;
        changed.replace(first, b.find('\n', first) - first, value);
        return resumeRefusal(Checkpoint::sealed(changed));
    };
    for (const char* d : {"0", "-1", "-0"})
        EXPECT_NE(oneValue("numbers state.diameter", d).find("state.diameter: disk 1 is"),
                  std::string::npos)
            << d;
    EXPECT_NE(oneValue("numbers state.mass", "0").find("state.mass: disk 1 is 0, allowed > 0"),
              std::string::npos);
    EXPECT_NE(oneValue("numbers state.role", "3").find("state.role: holds 3"), std::string::npos);
    EXPECT_NE(oneValue("numbers state.x", "1e300").find("state.x: disk 1 lies beyond"),
              std::string::npos);
    EXPECT_NE(oneValue("integers state.imageX", "4294967296").find("out of the range of an int"),
              std::string::npos);
    {
        // The cell engine saves no value (by id) or 1 (by position): any other is refused.
        const std::string none = "\nnumbers engine 0\n";
        ASSERT_NE(b.find(none), std::string::npos);
        std::string changed = b;
        changed.replace(b.find(none), none.size(), "\nnumbers engine 1\n1e300\n");
        EXPECT_NE(resumeRefusal(Checkpoint::sealed(changed))
                      .find("engine: engine 'cells': 1 saved values; it keeps 0 or 1"),
                  std::string::npos);
    }
    // Bytes after "end", and no "end".
    EXPECT_NE(resumeRefusal(Checkpoint::sealed(b + "x\n")).find("bytes after 'end'"),
              std::string::npos);
    EXPECT_NE(resumeRefusal(Checkpoint::sealed(b.substr(0, b.size() - 4))).find("no 'end'"),
              std::string::npos);
}

TEST(Checkpoint, ARoundTripIsBitExact) {
    Checkpoint c;
    const double tiny = std::numeric_limits<double>::denorm_min();
    c.numbers["reals"] = {0.0,
                          -0.0,
                          0.1,
                          1.0 / 3.0,
                          -std::numbers::pi,
                          tiny,
                          -tiny * 12345,
                          std::numeric_limits<double>::min(),
                          std::numeric_limits<double>::max(),
                          -std::numeric_limits<double>::max(),
                          std::bit_cast<double>(std::uint64_t{0x3ff0000000000001})};
    for (std::uint64_t k = 0; k < 1000; ++k) {
        const double v = std::bit_cast<double>(k * 0x9e3779b97f4a7c15ull);
        if (std::isfinite(v)) c.numbers["random"].push_back(v);
    }
    // A seed above 2^53 (no double holds it) and the extremes of an int64.
    c.integers["info.seed"] = {static_cast<std::int64_t>((std::uint64_t{1} << 53) + 1)};
    c.integers["extremes"] = {std::numeric_limits<std::int64_t>::min(),
                              std::numeric_limits<std::int64_t>::max(), -1, 0};
    c.integers["empty"] = {};
    c.texts["text"] = std::string("two\nlines\0and a NUL, then end\nend\n", 34);
    c.texts["none"] = "";
    const std::string bytes = c.format();
    const Checkpoint back = Checkpoint::parse(bytes, "mem");
    for (const auto& [name, v] : c.numbers) {
        ASSERT_EQ(back.array(name).size(), v.size()) << name;
        EXPECT_EQ(std::memcmp(back.array(name).data(), v.data(), v.size() * sizeof(double)), 0)
            << name;
    }
    EXPECT_EQ(back.integers, c.integers);
    EXPECT_EQ(back.texts, c.texts);
    EXPECT_EQ(back.format(), bytes);
    EXPECT_EQ(static_cast<std::uint64_t>(back.integerArray("info.seed")[0]),
              (std::uint64_t{1} << 53) + 1);

    // Through a run: stopped and resumed from a seed above 2^53, the summary keeps the seed.
    const std::uint64_t seed = (std::uint64_t{1} << 60) + 3;
    const Scene sc = parseScene("[packing]\nN0 = 12\nseed = " + std::to_string(seed) +
                                    "\n[run]\nstrain = 0.002\nprogress = false\n",
                                "t");
    const fs::path dir = fs::temp_directory_path() / "granshear_checkpoint_seed";
    fs::remove_all(dir);
    ASSERT_TRUE(runScene(sc, preparePacking(sc), dir.string(), RunControl{5}).interrupted);
    const Checkpoint saved = Checkpoint::read((dir / "checkpoint.txt").string());
    EXPECT_EQ(static_cast<std::uint64_t>(saved.integerArray("info.seed").at(0)), seed);
    EXPECT_EQ(saved.format(), readFile(dir / "checkpoint.txt"));
    EXPECT_FALSE(resumeRun(dir.string()).interrupted);
    EXPECT_NE(readFile(dir / "summary.json").find("\"seed\": " + std::to_string(seed)),
              std::string::npos);
}

TEST(Checkpoint, AFileWrittenInPiecesIsItsTextByteForByte) {
    // write() streams the file in pieces of about 1 MiB, hashed as they pass (a million disks
    // never stand whole in memory): over several pieces, the bytes are format()'s, a text
    // entry falls across a piece boundary, and the file reads back.
    Checkpoint c;
    for (std::size_t k = 0; k < 200000; ++k) {
        c.numbers["a"].push_back(1.0 / static_cast<double>(k + 3));
        c.integers["b"].push_back(static_cast<std::int64_t>(k * 2654435761u));
    }
    c.texts["t"] = std::string(3u << 20, 'x') + "\nend\n";
    const fs::path dir = freshTestDirectory("checkpoint");
    const std::string path = (dir / "checkpoint.txt").string();
    c.write(path);
    const std::string bytes = readFile(path);
    EXPECT_GT(bytes.size(), std::size_t{6} << 20);
    EXPECT_TRUE(bytes == c.format());
    EXPECT_EQ(Checkpoint::read(path).format(), bytes);
    EXPECT_EQ(Checkpoint::sealed(bytes.substr(0, bytes.rfind("checksum "))), bytes);
}

} // namespace
} // namespace granshear::test
