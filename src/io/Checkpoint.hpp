#pragma once
/// \file Checkpoint.hpp
/// A checkpoint: named arrays of doubles (stored as C99 hex floats, so every bit survives),
/// named arrays of integers (decimal: a seed or an id keeps all 64 bits) and named texts, in one
/// file written atomically. What goes in it is listed once, by a visit(archive) of the object
/// checkpointed, and CheckpointSaver / CheckpointLoader walk that one list in either direction.

#include <cstdint>
#include <map>
#include <string>
#include <vector>

namespace granshear {

class Checkpoint {
public:
    std::map<std::string, std::vector<double>> numbers;
    std::map<std::string, std::vector<std::int64_t>> integers;
    std::map<std::string, std::string> texts;

    void put(const std::string& name, double v) { numbers[name] = {v}; }
    double get(const std::string& name) const;
    const std::vector<double>& array(const std::string& name) const;
    const std::string& text(const std::string& name) const;

    void write(const std::string& path) const;
    /// Throws std::invalid_argument naming the file when it is missing or malformed.
    static Checkpoint read(const std::string& path);
    const std::vector<std::int64_t>& integerArray(const std::string& name) const;
};

/// visit(archive) calls archive.field(name, member) for every member and
/// archive.custom(name, get, set) for state kept elsewhere (get() → numbers, set(numbers)).
struct CheckpointSaver {
    Checkpoint& c;
    void field(const std::string& n, const std::vector<double>& v) { c.numbers[n] = v; }
    void field(const std::string& n, const double& v) { c.numbers[n] = {v}; }
    void field(const std::string& n, const std::vector<std::int64_t>& v) { c.integers[n] = v; }
    void field(const std::string& n, const std::vector<int>& v) {
        c.integers[n].assign(v.begin(), v.end());
    }
    void field(const std::string& n, const std::int64_t& v) { c.integers[n] = {v}; }
    void field(const std::string& n, const std::string& t) { c.texts[n] = t; }
    template <class Get, class Set>
    void custom(const std::string& n, Get get, Set) {
        c.numbers[n] = get();
    }
};

/// Throws std::invalid_argument naming the field when it is missing or of the wrong size.
struct CheckpointLoader {
    const Checkpoint& c;
    void field(const std::string& n, std::vector<double>& v) { v = c.array(n); }
    void field(const std::string& n, double& v) { v = c.get(n); }
    void field(const std::string& n, std::vector<std::int64_t>& v) { v = c.integerArray(n); }
    void field(const std::string& n, std::vector<int>& v);
    void field(const std::string& n, std::int64_t& v);
    void field(const std::string& n, std::string& t) { t = c.text(n); }
    template <class Get, class Set>
    void custom(const std::string& n, Get, Set set) {
        set(c.array(n));
    }
};

} // namespace granshear
