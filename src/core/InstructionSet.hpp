#pragma once
/// \file InstructionSet.hpp
/// The instruction sets the cell engine's hot loops (its pair loop and its list build) are
/// compiled for, chosen when the engine is prepared. The code is one; only its encoding differs
/// (AVX2's three-operand forms, no register copies), and no FMA is used on any set
/// (-ffp-contract=off), so every set gives the same bits (tests/test_engine_determinism.cpp).

#include <string>

namespace granshear {

enum class InstructionSet { Baseline, Avx2 };

/// "baseline" (x86-64's SSE2, or the target's own), "avx2".
const char* instructionSetName(InstructionSet set);
/// Whether this CPU (and this build) can run the set.
bool supports(InstructionSet set);
/// The widest set this CPU runs.
InstructionSet bestInstructionSet();

} // namespace granshear

/// GRANSHEAR_CLONES_AVX2 marks an element-wise loop over disks compiled for both, the loader
/// picking one by the CPU (an ifunc): each element takes the same operations either way, so it
/// needs no choosing. x86-64 with GCC or Clang;
/// elsewhere GRANSHEAR_HAS_AVX2 is 0 and only the baseline exists.
#if defined(__x86_64__) && defined(__GNUC__)
#define GRANSHEAR_HAS_AVX2 1
#define GRANSHEAR_CLONES_AVX2 [[gnu::target_clones("avx2", "default")]]
#else
#define GRANSHEAR_HAS_AVX2 0
#define GRANSHEAR_CLONES_AVX2
#endif

/// Marks a lambda (or function) to be inlined into its caller, and so compiled for the caller's
/// instruction set (callOn).
#define GRANSHEAR_INLINE __attribute__((always_inline))

namespace granshear {

/// What callOn passes f: the set f is compiled for, known at compile time, for the few lines
/// that must name one set's own instructions (the rest is written once, for every set).
template <InstructionSet S>
struct CompiledFor {
    static constexpr InstructionSet set = S;
};

namespace detail {
#if GRANSHEAR_HAS_AVX2
template <class F>
[[gnu::target("avx2")]] void callAvx2(const F& f) {
    f(CompiledFor<InstructionSet::Avx2>{});
}
#endif
} // namespace detail

/// Calls f(CompiledFor<set>{}) compiled for `set`: f, and every lambda and function it calls that
/// should be compiled alike, must be GRANSHEAR_INLINE (what is called, not inlined, runs as the
/// baseline).
template <class F>
void callOn(InstructionSet set, const F& f) {
#if GRANSHEAR_HAS_AVX2
    if (set == InstructionSet::Avx2) return detail::callAvx2(f);
#endif
    (void)set;
    f(CompiledFor<InstructionSet::Baseline>{});
}

} // namespace granshear
