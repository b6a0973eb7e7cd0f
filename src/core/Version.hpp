#pragma once
/// \file Version.hpp
/// granshear's version (CMake's project version) and the git commit it was built from,
/// recorded in every output.
///
/// kResultsVersion numbers the results granshear produces: it is bumped in the same change
/// that alters any number a run writes (a new force law rounding, a changed seed stream, a
/// changed summary). It is recorded in summary.json and printed by --version; the paper study
/// caches runs and packings under it, so a bumped version never reuses a stale run.

#ifndef GRANSHEAR_VERSION
#define GRANSHEAR_VERSION "unknown"
#endif

namespace granshear {
/// The commit the binary was built from (cmake/WriteGitCommit.cmake, at every build):
/// 12 hex digits, "-dirty" when tracked files differed from it, "unknown" outside git.
const char* gitCommit();

inline constexpr int kResultsVersion = 5; // 5: L-BFGS algebra in fixed chunks
} // namespace granshear
