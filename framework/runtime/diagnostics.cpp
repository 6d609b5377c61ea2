#include "runtime/diagnostics.hpp"

namespace sensorflow::runtime {

std::string Diagnostics::format() const {
    std::string out;
    for (const Diagnostic& d : items_) {
        out += d.where.known() ? d.where.str() + ": " : std::string();
        out += "error: " + d.message + "\n";
        if (!d.hint.empty()) out += "  hint: " + d.hint + "\n";
    }
    return out;
}

} // namespace sensorflow::runtime
