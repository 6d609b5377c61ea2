#include "runtime/diagnostics.hpp"

#include <cstdio>

namespace sensorflow::runtime {

std::string printable(std::string_view text) {
    std::string out;
    out.reserve(text.size());
    for (const char ch : text) {
        const auto c = static_cast<unsigned char>(ch);
        if (c == '\n') {
            out += "\\n";
        } else if (c == '\t') {
            out += "\\t";
        } else if (c == '\r') {
            out += "\\r";
        } else if (c < 0x20 || c == 0x7f) {
            char buf[8];
            std::snprintf(buf, sizeof buf, "\\x%02x", c);
            out += buf;
        } else {
            out += ch;
        }
    }
    return out;
}

std::string Diagnostics::format() const {
    std::string out;
    for (const Diagnostic& d : items_) {
        out += d.where.known() ? printable(d.where.str()) + ": " : std::string();
        out += "error: " + printable(d.message) + "\n";
        if (!d.hint.empty()) out += "  hint: " + printable(d.hint) + "\n";
    }
    return out;
}

} // namespace sensorflow::runtime
