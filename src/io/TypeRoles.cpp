#include "io/TypeRoles.hpp"

#include <charconv>
#include <stdexcept>

namespace granshear {

TypeRoles TypeRoles::standard() {
    TypeRoles t;
    t.role_ = {{1, Role::Bulk},   {2, Role::Bulk}, {3, Role::Bottom},
               {4, Role::Bottom}, {5, Role::Top},  {6, Role::Top}};
    return t;
}

TypeRoles TypeRoles::fromAssignments(const std::vector<std::string>& assignments) {
    TypeRoles t;
    for (const std::string& a : assignments) {
        const auto bad = [&](const std::string& why) {
            throw std::invalid_argument("--role '" + a + "': " + why +
                                        " (expected role=type[,type...], role bulk, bottom or "
                                        "top, types integers >= 1)");
        };
        const auto eq = a.find('=');
        if (eq == std::string::npos) bad("no '='");
        const std::string name = a.substr(0, eq);
        const Role r = name == "bulk"     ? Role::Bulk
                       : name == "bottom" ? Role::Bottom
                       : name == "top"    ? Role::Top
                                          : (bad("unknown role '" + name + "'"), Role::Bulk);
        std::string_view rest(a);
        rest.remove_prefix(eq + 1);
        if (rest.empty()) bad("no types");
        while (!rest.empty()) {
            const auto comma = rest.find(',');
            const std::string_view item = rest.substr(0, comma);
            long type = 0;
            const auto [p, ec] = std::from_chars(item.data(), item.data() + item.size(), type);
            if (item.empty() || ec != std::errc{} || p != item.data() + item.size() || type < 1)
                bad("type '" + std::string(item) + "' is not an integer >= 1");
            if (t.role_.count(type)) bad("type " + std::to_string(type) + " is given twice");
            t.role_[type] = r;
            if (comma == std::string_view::npos) break;
            rest.remove_prefix(comma + 1);
            if (rest.empty()) bad("a trailing comma");
        }
    }
    return t;
}

std::optional<Role> TypeRoles::roleOf(long type) const {
    const auto it = role_.find(type);
    if (it == role_.end()) return std::nullopt;
    return it->second;
}

std::string TypeRoles::describe() const {
    std::string out;
    for (const auto& [r, name] :
         {std::pair{Role::Bulk, "bulk"}, {Role::Bottom, "bottom"}, {Role::Top, "top"}}) {
        std::string types;
        for (const auto& [type, role] : role_) {
            if (role != r) continue;
            if (!types.empty()) types.push_back(',');
            types.append(std::to_string(type));
        }
        if (types.empty()) continue;
        if (!out.empty()) out.push_back(' ');
        out.append(name).append("=").append(types);
    }
    return out;
}

int standardType(Role role, bool large) {
    const int size = large ? 1 : 0;
    switch (role) {
    case Role::Bulk:
        return 1 + size;
    case Role::Bottom:
        return 3 + size;
    case Role::Top:
        return 5 + size;
    }
    return 1 + size;
}

} // namespace granshear
