// A parameter value as written in a graph file (or on the command line), with where it was written.
// Blocks read nested parameters (model component lists, matrices) through this type, and report a
// bad value with ConfigError(value.where(), ...) so that the user sees the file, line and column.
#pragma once

#include "sensorflow/errors.hpp"
#include "sensorflow/source_location.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <variant>
#include <vector>

namespace sensorflow {

class Value {
public:
    enum class Kind { none, boolean, integer, real, string, array, table };
    using Array = std::vector<Value>;
    using Table = std::vector<std::pair<std::string, Value>>; ///< keeps the file's order

    Value() = default;
    Value(bool v, SourceLocation where = {}) : data_(v), where_(std::move(where)) {}
    Value(int v, SourceLocation where = {}) : data_(std::int64_t{v}), where_(std::move(where)) {}
    Value(std::int64_t v, SourceLocation where = {}) : data_(v), where_(std::move(where)) {}
    Value(double v, SourceLocation where = {}) : data_(v), where_(std::move(where)) {}
    Value(const char* v, SourceLocation where = {}) : data_(std::string(v)), where_(std::move(where)) {}
    Value(std::string v, SourceLocation where = {}) : data_(std::move(v)), where_(std::move(where)) {}
    Value(Array v, SourceLocation where = {}) : data_(std::move(v)), where_(std::move(where)) {}
    Value(Table v, SourceLocation where = {}) : data_(std::move(v)), where_(std::move(where)) {}

    Kind kind() const { return static_cast<Kind>(data_.index()); }
    bool is_none() const { return kind() == Kind::none; }
    bool is_bool() const { return kind() == Kind::boolean; }
    bool is_integer() const { return kind() == Kind::integer; }
    bool is_number() const { return kind() == Kind::integer || kind() == Kind::real; }
    bool is_string() const { return kind() == Kind::string; }
    bool is_array() const { return kind() == Kind::array; }
    bool is_table() const { return kind() == Kind::table; }

    const SourceLocation& where() const { return where_; }
    void set_where(SourceLocation where) { where_ = std::move(where); }

    // Typed access. These throw ConfigError (naming this value's location) on a kind mismatch.
    bool as_bool() const;
    std::int64_t as_integer() const;
    double as_real() const; ///< integers convert
    const std::string& as_string() const;
    const Array& as_array() const;
    const Table& as_table() const;
    /// A flat array of numbers.
    std::vector<double> as_reals() const;
    /// An array of equally long arrays of numbers, row by row.
    std::vector<std::vector<double>> as_real_rows() const;

    /// Table lookup: nullptr when absent (or when this is not a table).
    const Value* find(std::string_view key) const;
    /// Table lookup that throws ConfigError naming the missing key and this table's location.
    const Value& at(std::string_view key) const;

    /// TOML spelling of the value, for plans and error messages.
    std::string to_toml() const;

    static const char* kind_name(Kind kind);

private:
    std::variant<std::monostate, bool, std::int64_t, double, std::string, Array, Table> data_;
    SourceLocation where_;
};

} // namespace sensorflow

#include "sensorflow/detail/value_impl.hpp"
