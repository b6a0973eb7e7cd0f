#include "core/InstructionSet.hpp"

namespace granshear {

const char* instructionSetName(InstructionSet set) {
    return set == InstructionSet::Avx2 ? "avx2" : "baseline";
}

bool supports(InstructionSet set) {
    if (set == InstructionSet::Baseline) return true;
#if GRANSHEAR_HAS_AVX2
    return __builtin_cpu_supports("avx2");
#else
    return false;
#endif
}

InstructionSet bestInstructionSet() {
    return supports(InstructionSet::Avx2) ? InstructionSet::Avx2 : InstructionSet::Baseline;
}

} // namespace granshear
