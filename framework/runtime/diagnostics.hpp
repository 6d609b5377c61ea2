// Errors found while loading and checking a graph. Validation collects all of them before
// anything runs, so that a user fixes a graph file in one pass.
#pragma once

#include <sensorflow/source_location.hpp>

#include <stdexcept>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::runtime {

/// `text` with control characters escaped (\n, \t, \x01): what a message quotes from a file or
/// the command line never moves the cursor or rings the terminal.
std::string printable(std::string_view text);

struct Diagnostic {
    SourceLocation where;
    std::string message;
    std::string hint; ///< how to fix it; may be empty
};

class Diagnostics {
public:
    void error(SourceLocation where, std::string message, std::string hint = {}) {
        items_.push_back({std::move(where), std::move(message), std::move(hint)});
    }
    bool empty() const { return items_.empty(); }
    std::size_t size() const { return items_.size(); }
    const std::vector<Diagnostic>& items() const { return items_; }
    /// "file:line:col: error: message" lines, each followed by "  hint: ..." when there is one.
    std::string format() const;

private:
    std::vector<Diagnostic> items_;
};

/// Thrown when a graph cannot run; carries every error found.
class GraphError : public std::runtime_error {
public:
    explicit GraphError(Diagnostics diagnostics)
        : std::runtime_error(diagnostics.format())
        , diagnostics_(std::move(diagnostics)) {}
    const Diagnostics& diagnostics() const { return diagnostics_; }

private:
    Diagnostics diagnostics_;
};

} // namespace sensorflow::runtime
