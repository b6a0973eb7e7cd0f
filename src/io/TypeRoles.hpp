#pragma once
/// \file TypeRoles.hpp
/// Which LAMMPS atom types are bulk, bottom-boundary and top-boundary disks. granshear's own
/// files use MODEL.md §2b's numbering (1, 2 bulk; 3, 4 bottom; 5, 6 top); other codes' files are
/// mapped with `--role bulk=1,2 --role bottom=3 --role top=4`. A disk's size always comes from
/// its diameter, never from its type.

#include "core/State.hpp"

#include <map>
#include <optional>
#include <string>
#include <vector>

namespace granshear {

class TypeRoles {
public:
    /// MODEL.md §2b: types 1–6.
    static TypeRoles standard();
    /// From "role=type,type,..." assignments (role: bulk, bottom, top). Types left out have no
    /// role, and a file using them is refused. Throws std::invalid_argument naming the bad text.
    static TypeRoles fromAssignments(const std::vector<std::string>& assignments);

    std::optional<Role> roleOf(long type) const;
    std::string describe() const; ///< "bulk=1,2 bottom=3,4 top=5,6"

private:
    std::map<long, Role> role_;
};

/// LAMMPS type of a disk when granshear writes a file (MODEL.md §2b): 1/2 small/large bulk,
/// 3/4 bottom, 5/6 top; "large" is any diameter above the smallest in the state.
int standardType(Role role, bool large);

} // namespace granshear
