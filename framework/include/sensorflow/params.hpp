// The parameters a block receives in start(): checked against its spec, defaults filled in, paths
// resolved. Accessors throw ConfigError pointing at the value's place in the graph file.
#pragma once

#include "sensorflow/value.hpp"

#include <string>
#include <string_view>
#include <vector>

namespace sensorflow {

class Parameters {
public:
    Parameters() = default;
    explicit Parameters(Value::Table values, SourceLocation block_location = {})
        : values_(std::move(values)), block_where_(std::move(block_location)) {}

    bool has(std::string_view name) const { return find(name) != nullptr; }
    const Value& value(std::string_view name) const {
        if (const Value* v = find(name)) return *v;
        throw ConfigError("parameter '" + std::string(name) + "' is not set", block_where_,
                          "add " + std::string(name) + " = ... to the block's table");
    }
    double real(std::string_view name) const { return value(name).as_real(); }
    std::int64_t integer(std::string_view name) const { return value(name).as_integer(); }
    bool boolean(std::string_view name) const { return value(name).as_bool(); }
    const std::string& string(std::string_view name) const { return value(name).as_string(); }
    std::vector<double> reals(std::string_view name) const { return value(name).as_reals(); }
    std::vector<std::string> strings(std::string_view name) const {
        std::vector<std::string> out;
        for (const Value& v : value(name).as_array()) out.push_back(v.as_string());
        return out;
    }
    /// Where the parameter was written (or the block's table, for defaulted parameters).
    SourceLocation where(std::string_view name) const {
        const Value* v = find(name);
        return v && v->where().known() ? v->where() : block_where_;
    }
    /// Throws a ConfigError about one parameter, at its location.
    [[noreturn]] void fail(std::string_view name, const std::string& message,
                           std::string hint = {}) const {
        throw error(name, message, std::move(hint));
    }
    /// The error fail() throws, to report with StartContext::problem() and go on checking.
    ConfigError error(std::string_view name, const std::string& message,
                      std::string hint = {}) const {
        return ConfigError(std::string(name) + ": " + message, where(name), std::move(hint));
    }

    const Value::Table& all() const { return values_; }
    const SourceLocation& block_location() const { return block_where_; }

private:
    const Value* find(std::string_view name) const {
        for (const auto& [k, v] : values_)
            if (k == name) return &v;
        return nullptr;
    }
    Value::Table values_;
    SourceLocation block_where_;
};

} // namespace sensorflow
