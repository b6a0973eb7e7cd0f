#pragma once
/// \file Checkpoint.hpp
/// A checkpoint: named arrays of doubles (shortest round-trip decimals, so every bit survives),
/// named arrays of integers (decimal: a seed or an id keeps all 64 bits) and named texts, in one
/// file written atomically. What goes in it is listed once, by a visit(archive) of the object
/// checkpointed, and CheckpointSaver / CheckpointLoader walk that one list in either direction.
///
/// The file (version 3):
///
///     granshear-checkpoint 3
///     numbers <name> <count>     then <count> lines, one finite double each
///     integers <name> <count>    then <count> lines, one 64-bit integer each
///     text <name> <count>        then <count> bytes and a newline
///     end
///     checksum xxh3-64 <16 lowercase hex digits: XXH3-64 of every byte before this line>
///
/// Reading verifies the checksum before it parses anything, then parses strictly: names unique
/// ([A-Za-z0-9_.]), counts bounded by the bytes left, every number whole and finite, nothing
/// after `end`. Whether the values describe a run is the loader's business (ShearRun.cpp).

#include "io/AtomicFile.hpp"

#include <cstdint>
#include <limits>
#include <map>
#include <stdexcept>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace granshear {

class Checkpoint {
public:
    std::map<std::string, std::vector<double>> numbers;
    std::map<std::string, std::vector<std::int64_t>> integers;
    std::map<std::string, std::string> texts;
    std::string source = "checkpoint"; ///< the file it was read from, for messages
    std::map<std::string, long> lines; ///< each entry's line in that file

    void put(const std::string& name, double v) { numbers[name] = {v}; }
    double get(const std::string& name) const;
    const std::vector<double>& array(const std::string& name) const;
    const std::vector<std::int64_t>& integerArray(const std::string& name) const;
    const std::string& text(const std::string& name) const;

    /// Throws std::invalid_argument "<source>:<line>: <name>: <what>".
    [[noreturn]] void refuse(const std::string& name, const std::string& what) const;

    /// The file's bytes, checksum line included.
    std::string format() const;
    /// Writes format()'s bytes atomically, streamed: never the whole text in memory.
    void write(const std::string& path) const;
    /// Throws std::invalid_argument naming the file (and the line and field) when it is
    /// missing, altered, truncated, of another version or malformed.
    static Checkpoint read(const std::string& path);
    /// read() of bytes already in memory; `source` names them in messages.
    static Checkpoint parse(std::string_view bytes, const std::string& source);
    /// `body` with its checksum line appended, as format() ends (for tests and fuzzing).
    static std::string sealed(std::string body);

private:
    /// format()'s bytes, handed to `sink` in pieces.
    void emit(const TextSink& sink) const;
};

/// What a loaded field must hold (CheckpointLoader checks it; CheckpointSaver ignores it): one
/// value per disk (as many as the first per-disk field loaded, and at least one) or any count,
/// and every value within [min, max], min itself excluded when `above`. (Every number the file
/// holds is finite already.)
struct FieldRule {
    bool perDisk = false;
    double min = -std::numeric_limits<double>::infinity();
    double max = std::numeric_limits<double>::infinity();
    bool above = false;
};

/// visit(archive) calls archive.field(name, member[, rule]) for every member and
/// archive.custom(name, get, set[, rule]) for state kept elsewhere (get() → numbers,
/// set(numbers)); archive.optionalField(name, text) for a text older files lack.
/// Saving moves the arrays and texts a visit gives it into the checkpoint, and frees those it
/// converts, as it goes: what is visited is a copy about to be dropped (RunCheckpoint::save), and
/// a million disks' checkpoint then holds its fields once, not also in that copy.
struct CheckpointSaver {
    Checkpoint& c;
    void field(const std::string& n, std::vector<double>& v, FieldRule = {}) {
        c.numbers[n] = std::move(v);
    }
    void field(const std::string& n, const double& v, FieldRule = {}) { c.numbers[n] = {v}; }
    void field(const std::string& n, std::vector<std::int64_t>& v, FieldRule = {}) {
        c.integers[n] = std::move(v);
    }
    void field(const std::string& n, std::vector<int>& v, FieldRule = {}) {
        c.integers[n].assign(v.begin(), v.end());
        std::vector<int>().swap(v);
    }
    void field(const std::string& n, const std::int64_t& v, FieldRule = {}) { c.integers[n] = {v}; }
    void field(const std::string& n, std::string& t) { c.texts[n] = std::move(t); }
    void optionalField(const std::string& n, std::string& t) { field(n, t); }
    template <class Get, class Set>
    void custom(const std::string& n, Get get, Set, FieldRule = {}) {
        c.numbers[n] = get();
    }
};

/// CheckpointSaver's inverse, for a checkpoint just saved from the caller's own fields: moves
/// each field back out of it (unchecked: they are the caller's own), so that a run can lend its
/// state to its checkpoint instead of copying it. Throws std::out_of_range for a field `c` lacks.
struct CheckpointTaker {
    Checkpoint& c;
    void field(const std::string& n, std::vector<double>& v, FieldRule = {}) {
        v = std::move(c.numbers.at(n));
    }
    void field(const std::string& n, double& v, FieldRule = {}) { v = c.numbers.at(n).at(0); }
    void field(const std::string& n, std::vector<std::int64_t>& v, FieldRule = {}) {
        v = std::move(c.integers.at(n));
    }
    void field(const std::string& n, std::vector<int>& v, FieldRule = {}) {
        std::vector<std::int64_t>& saved = c.integers.at(n);
        v.assign(saved.begin(), saved.end()); // each was an int when saved
        std::vector<std::int64_t>().swap(saved);
    }
    void field(const std::string& n, std::int64_t& v, FieldRule = {}) {
        v = c.integers.at(n).at(0);
    }
    void field(const std::string& n, std::string& t) { t = std::move(c.texts.at(n)); }
    void optionalField(const std::string& n, std::string& t) { field(n, t); }
    template <class Get, class Set>
    void custom(const std::string& n, Get, Set set, FieldRule = {}) {
        set(c.numbers.at(n));
    }
};

/// Throws std::invalid_argument naming the file, line and field when a field is missing, of the
/// wrong count or outside its rule, or refused by a custom setter (whose std::invalid_argument
/// is given the file and field).
struct CheckpointLoader {
    const Checkpoint& c;
    std::size_t disks = 0;   ///< the count of the first per-disk field loaded (0: none yet)
    std::string countedBy{}; ///< that field, named when another disagrees (it may be the one cut)

    void field(const std::string& n, std::vector<double>& v, FieldRule r = {}) {
        v = c.array(n);
        check(n, v, r);
    }
    void field(const std::string& n, double& v, FieldRule r = {}) {
        v = c.get(n);
        check(n, std::vector<double>{v}, r);
    }
    void field(const std::string& n, std::vector<std::int64_t>& v, FieldRule r = {}) {
        v = c.integerArray(n);
        check(n, v, r);
    }
    void field(const std::string& n, std::vector<int>& v, FieldRule r = {});
    void field(const std::string& n, std::int64_t& v, FieldRule r = {});
    void field(const std::string& n, std::string& t) { t = c.text(n); }
    /// A text that checkpoints of this version written before it was added lack: left empty.
    void optionalField(const std::string& n, std::string& t) {
        t = c.texts.count(n) ? c.text(n) : std::string();
    }
    template <class Get, class Set>
    void custom(const std::string& n, Get, Set set, FieldRule r = {}) {
        const std::vector<double>& v = c.array(n);
        check(n, v, r);
        try {
            set(v);
        } catch (const std::invalid_argument& e) {
            c.refuse(n, e.what());
        }
    }

private:
    /// Refuses `n` unless `v` keeps rule `r`.
    template <class T>
    void check(const std::string& n, const std::vector<T>& v, FieldRule r);
};

} // namespace granshear
