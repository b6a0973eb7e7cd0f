#include "io/DataFile.hpp"

#include "io/AtomicFile.hpp"

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <fstream>
#include <iterator>
#include <map>
#include <numbers>
#include <sstream>
#include <stdexcept>
#include <vector>

#ifndef GRANSHEAR_VERSION
#define GRANSHEAR_VERSION "unknown"
#endif

namespace granshear {

namespace {
double sphereVolume(double d) {
    return 4.0 / 3.0 * std::numbers::pi * std::pow(0.5 * d, 3);
}

int typeOf(const State& s, std::size_t i, double dSmall) {
    const int size = s.diameter[i] == dSmall ? 0 : 1;
    switch (s.role[i]) {
    case Role::Bulk:
        return 1 + size;
    case Role::Bottom:
        return 3 + size;
    case Role::Top:
        return 5 + size;
    }
    return 1;
}
} // namespace

std::string formatDataFile(const State& s, const PackingInfo& info) {
    const bool walled = !s.box.periodicY;
    const double dSmall = *std::min_element(s.diameter.begin(), s.diameter.end());
    std::ostringstream o;
    char buf[512];
    std::snprintf(buf, sizeof buf,
                  "LAMMPS data file: granshear %s N0 %ld Lx %.17g Ly %.17g h %.17g phi %.17g "
                  "seed %llu walls %d\n\n",
                  GRANSHEAR_VERSION, info.N0, s.box.Lx, s.box.Ly, walled ? info.h : 0.0, info.phi,
                  static_cast<unsigned long long>(info.seed), walled ? 1 : 0);
    o << buf << s.size() << " atoms\n" << (walled ? 6 : 2) << " atom types\n\n";
    const double ylo = walled ? -info.h : 0.0;
    const double yhi = walled ? s.box.Ly + info.h : s.box.Ly;
    std::snprintf(buf, sizeof buf, "0 %.17g xlo xhi\n%.17g %.17g ylo yhi\n-0.5 0.5 zlo zhi\n\n",
                  s.box.Lx, ylo, yhi);
    o << buf << "Atoms # sphere\n\n";
    for (std::size_t i = 0; i < s.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%zu %d %.17g %.17g %.17g %.17g 0 %d %d 0\n", i + 1,
                      typeOf(s, i, dSmall), s.diameter[i], s.mass[i] / sphereVolume(s.diameter[i]),
                      s.x[i], s.y[i], s.imageX[i], walled ? 0 : s.imageY[i]);
        o << buf;
    }
    o << "\nVelocities\n\n";
    for (std::size_t i = 0; i < s.size(); ++i) {
        std::snprintf(buf, sizeof buf, "%zu %.17g %.17g 0 0 0 0\n", i + 1, s.vx[i], s.vy[i]);
        o << buf;
    }
    return o.str();
}

void writeDataFile(const std::string& path, const State& s, const PackingInfo& info) {
    writeFileAtomically(path, formatDataFile(s, info));
}

State readDataFile(const std::string& path, PackingInfo* infoOut) {
    std::ifstream in(path);
    if (!in) throw std::invalid_argument(path + ": cannot read the packing file");
    auto fail = [&](long line, const std::string& what) {
        throw std::invalid_argument(path + ":" + std::to_string(line) + ": " + what);
    };
    std::string line;
    long lineNo = 1;
    std::getline(in, line);
    // Header comment: "... granshear <version> N0 n Lx a Ly b h c phi d seed e walls w".
    std::map<std::string, std::string> header;
    {
        std::istringstream ws(line);
        std::vector<std::string> words{std::istream_iterator<std::string>(ws), {}};
        for (std::size_t k = 0; k + 1 < words.size(); ++k) header[words[k]] = words[k + 1];
    }
    for (const char* key : {"N0", "Lx", "Ly", "h", "phi", "seed", "walls"})
        if (!header.count(key))
            fail(1, std::string("not a granshear packing: the first line lacks '") + key + "'");
    State s;
    PackingInfo info;
    try {
        s.box.Lx = std::stod(header["Lx"]);
        s.box.Ly = std::stod(header["Ly"]);
        info.N0 = std::stol(header["N0"]);
        info.h = std::stod(header["h"]);
        info.phi = std::stod(header["phi"]);
        info.seed = std::stoull(header["seed"]);
        s.box.periodicY = header["walls"] == "0";
    } catch (const std::exception&) {
        fail(1, "malformed geometry in the first line");
    }
    if (!(s.box.Lx > 0 && s.box.Ly > 0 && std::isfinite(s.box.Lx) && std::isfinite(s.box.Ly)))
        fail(1, "Lx and Ly must be finite and > 0");

    long atoms = -1;
    std::vector<bool> seenAtom, seenVelocity;
    std::string section;
    while (std::getline(in, line)) {
        ++lineNo;
        const auto hash = line.find('#');
        std::string body = line.substr(0, hash);
        std::istringstream ls(body);
        std::vector<std::string> w{std::istream_iterator<std::string>(ls), {}};
        if (w.empty()) continue;
        if (w.size() >= 2 && w[1] == "atoms") {
            atoms = std::stol(w[0]);
            if (atoms < 2) fail(lineNo, "atoms must be >= 2");
            const Box box = s.box;
            s = State{};
            s.box = box;
            for (long k = 0; k < atoms; ++k) s.addDisk(0, 0, 1);
            seenAtom.assign(static_cast<std::size_t>(atoms), false);
            seenVelocity.assign(static_cast<std::size_t>(atoms), false);
            continue;
        }
        if (w[0] == "Atoms" || w[0] == "Velocities") {
            if (atoms < 0) fail(lineNo, "section before the atom count");
            section = w[0];
            continue;
        }
        if (section.empty()) continue; // header lines: types, box bounds
        try {
            const long id = std::stol(w[0]);
            if (id < 1 || id > atoms)
                fail(lineNo, "atom id out of range 1.." + std::to_string(atoms));
            const auto i = static_cast<std::size_t>(id - 1);
            if (section == "Atoms") {
                if (w.size() != 10) fail(lineNo, "Atoms lines need 10 fields (atom_style sphere)");
                const int type = std::stoi(w[1]);
                if (type < 1 || type > 6) fail(lineNo, "atom type must be 1..6");
                s.diameter[i] = std::stod(w[2]);
                const double density = std::stod(w[3]);
                if (!(s.diameter[i] > 0 && density > 0))
                    fail(lineNo, "diameter and density must be > 0");
                s.mass[i] = density * sphereVolume(s.diameter[i]);
                s.x[i] = std::stod(w[4]);
                s.y[i] = std::stod(w[5]);
                s.imageX[i] = std::stoi(w[7]);
                s.imageY[i] = std::stoi(w[8]);
                s.role[i] = type <= 2 ? Role::Bulk : type <= 4 ? Role::Bottom : Role::Top;
                seenAtom[i] = true;
            } else {
                if (w.size() != 7) fail(lineNo, "Velocities lines need 7 fields");
                s.vx[i] = std::stod(w[1]);
                s.vy[i] = std::stod(w[2]);
                seenVelocity[i] = true;
            }
        } catch (const std::invalid_argument&) {
            throw;
        } catch (const std::exception&) {
            fail(lineNo, "malformed number");
        }
    }
    if (atoms < 0) fail(lineNo, "no atom count");
    for (std::size_t i = 0; i < seenAtom.size(); ++i)
        if (!seenAtom[i]) fail(lineNo, "atom " + std::to_string(i + 1) + " missing from Atoms");
    for (std::size_t i = 0; i < s.size(); ++i)
        if (!std::isfinite(s.x[i]) || !std::isfinite(s.y[i]) || !std::isfinite(s.vx[i]) ||
            !std::isfinite(s.vy[i]))
            fail(lineNo, "atom " + std::to_string(i + 1) + " has a non-finite coordinate");
    if (infoOut) *infoOut = info;
    return s;
}

} // namespace granshear
