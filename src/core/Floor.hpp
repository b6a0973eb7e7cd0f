#pragma once
/// \file Floor.hpp
/// std::floor without the library call the x86-64 baseline makes of it (SSE2 has no rounding
/// instruction): the cell grid takes four floors per disk and list build, about 110 instructions
/// as calls and 25 inline.

#include <cmath>

namespace granshear {

/// The same bits as std::floor(v) for every double: ±0, infinities and NaN included.
inline double floorExact(double v) {
    if (!(std::fabs(v) < 0x1p52)) return v; // integral already, or ±∞, NaN: floor returns it
    // Truncation towards zero, the sign kept (so that −0.5 < t = −0 and −0 stays −0).
    const double t = std::copysign(static_cast<double>(static_cast<long long>(v)), v);
    return t > v ? t - 1.0 : t;
}

} // namespace granshear
