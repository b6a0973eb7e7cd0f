#pragma once
/// \file Checkpoint.hpp
/// A checkpoint: named arrays of doubles (stored as C99 hex floats, so every bit survives) and
/// named texts, in one file written atomically.

#include <map>
#include <string>
#include <vector>

namespace granshear {

class Checkpoint {
public:
    std::map<std::string, std::vector<double>> numbers;
    std::map<std::string, std::string> texts;

    void put(const std::string& name, double v) { numbers[name] = {v}; }
    double get(const std::string& name) const;
    const std::vector<double>& array(const std::string& name) const;
    const std::string& text(const std::string& name) const;

    void write(const std::string& path) const;
    /// Throws std::invalid_argument naming the file when it is missing or malformed.
    static Checkpoint read(const std::string& path);
};

} // namespace granshear
