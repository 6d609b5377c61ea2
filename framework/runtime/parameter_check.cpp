#include "runtime/parameter_check.hpp"

#include "runtime/nearest_name.hpp"

#include <cmath>
#include <system_error>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {

// Lexically, after making both absolute: a symbolic link inside `folder` may still lead out.
bool inside(const fs::path& path, const fs::path& folder) {
    std::error_code ec;
    const fs::path rel = fs::absolute(path, ec).lexically_normal().lexically_relative(
        fs::absolute(folder, ec).lexically_normal());
    return !rel.empty() && *rel.begin() != ".." && rel != ".";
}

std::string kind_hint(ParamType type) {
    switch (type) {
    case ParamType::boolean:
        return "write true or false";
    case ParamType::integer:
        return "write a whole number without a decimal point, e.g. 4";
    case ParamType::real:
        return "write a number, e.g. 2.5";
    case ParamType::string:
    case ParamType::input_path:
    case ParamType::output_path:
        return "write a string in double quotes";
    case ParamType::real_list:
        return "write a list of numbers, e.g. [1.0, 2.0]";
    case ParamType::string_list:
        return "write a list of strings, e.g. [\"a\", \"b\"]";
    case ParamType::input_path_list:
        return "write a list of file names, e.g. [\"a.csv\", \"b.csv\"]";
    case ParamType::real_matrix:
        return "write rows of numbers, e.g. [[1, 0], [0, 1]]";
    case ParamType::table:
        return "write an inline table { ... } or a [blocks.NAME.param] table";
    case ParamType::any:
        return {};
    }
    return {};
}

bool number_within(const ParamSpec& spec, double v) {
    if (!std::isfinite(v)) return !spec.min && !spec.max;
    if (spec.min && (spec.min_exclusive ? !(v > *spec.min) : !(v >= *spec.min))) return false;
    if (spec.max && (spec.max_exclusive ? !(v < *spec.max) : !(v <= *spec.max))) return false;
    return true;
}

// Empty string when the value is acceptable; otherwise what is wrong.
std::string type_problem(const ParamSpec& spec, const Value& v) {
    auto all_numbers = [](const Value::Array& a) {
        for (const Value& x : a)
            if (!x.is_number()) return false;
        return true;
    };
    switch (spec.type) {
    case ParamType::boolean:
        return v.is_bool() ? "" : "must be true or false";
    case ParamType::integer:
        return v.is_integer() ? "" : "must be an integer";
    case ParamType::real:
        return v.is_number() ? "" : "must be a number";
    case ParamType::string:
    case ParamType::input_path:
    case ParamType::output_path:
        return v.is_string() ? "" : "must be a string";
    case ParamType::real_list:
        return v.is_number() || (v.is_array() && all_numbers(v.as_array()))
                   ? ""
                   : "must be a list of numbers";
    case ParamType::string_list:
        if (v.is_array()) {
            for (const Value& x : v.as_array())
                if (!x.is_string()) return "must be a list of strings";
            return "";
        }
        return "must be a list of strings";
    case ParamType::input_path_list:
        if (v.is_array() && !v.as_array().empty()) {
            for (const Value& x : v.as_array())
                if (!x.is_string()) return "must be a list of file names";
            return "";
        }
        return "must be a non-empty list of file names";
    case ParamType::real_matrix:
        if (v.is_array() && !v.as_array().empty()) {
            std::size_t width = 0;
            for (const Value& row : v.as_array()) {
                if (!row.is_array() || !all_numbers(row.as_array()))
                    return "must be a matrix (a list of rows of numbers)";
                if (width == 0) width = row.as_array().size();
                if (row.as_array().size() != width || width == 0)
                    return "matrix rows must all have the same, non-zero length";
            }
            return "";
        }
        return "must be a matrix (a list of rows of numbers)";
    case ParamType::table:
        return v.is_table() ? "" : "must be a table";
    case ParamType::any:
        return "";
    }
    return "";
}

void check_limits(const ParamSpec& spec, const Value& v, const std::string& block,
                  Diagnostics& out) {
    if (!spec.min && !spec.max) return;
    auto check = [&](const Value& x) {
        if (!x.is_number()) return;
        const double d = x.as_real();
        if (!number_within(spec, d))
            out.error(x.where(), block + "." + spec.name + " = " + x.to_toml() + " is out of range",
                      "allowed: " + spec.limits_text() +
                          (spec.unit.empty() ? "" : " (" + spec.unit + ")"));
    };
    if (v.is_array())
        for (const Value& x : v.as_array()) {
            if (x.is_array())
                for (const Value& y : x.as_array()) check(y);
            else
                check(x);
        }
    else
        check(v);
}

// A file parameter's value (or one file of a list) made a path from the graph's folder (inputs,
// checked to exist) or inside the output folder (outputs).
Value resolve_path(const ParamSpec& spec, const BlockEntry& entry, const ParamEntry& given,
                   const Value& value, const PathBases& bases, Diagnostics& out) {
    fs::path path = value.as_string();
    if (path.is_relative()) {
        if (spec.type == ParamType::output_path)
            path = bases.output_dir / path;
        else
            path = (given.relative_to.empty() ? bases.graph_dir : given.relative_to) / path;
    }
    path = path.lexically_normal();
    if (spec.type == ParamType::output_path && !bases.outputs_anywhere &&
        !inside(path, bases.output_dir))
        out.error(value.where(),
                  entry.name + "." + spec.name + " = '" + value.as_string() +
                      "' would be written outside the output folder '" + bases.output_dir.string() +
                      "'",
                  "give a path relative to --out, or run with --allow-outside-out");
    // A per-channel path is checked once its channel is known (plan.cpp).
    if (spec.type != ParamType::output_path &&
        path.string().find(channel_placeholder) == std::string::npos) {
        std::error_code ec;
        if (!fs::exists(path, ec))
            out.error(value.where(), "input file '" + path.string() + "' not found",
                      given.from_command_line
                          ? "paths given with --set are relative to the current folder"
                          : "paths in a graph file are relative to the graph file's folder");
        else if (fs::is_directory(path, ec))
            out.error(value.where(), "input '" + path.string() + "' is a folder, not a file");
    }
    return Value(path.string(), value.where());
}

} // namespace

std::optional<ResolvedParameters> check_parameters(const BlockEntry& entry, const BlockSpec& spec,
                                                   const PathBases& bases, Diagnostics& out) {
    const std::size_t errors_before = out.size();
    std::vector<std::string> known;
    for (const ParamSpec& p : spec.params) known.push_back(p.name);

    Value::Table values;
    for (const ParamEntry& given : entry.params) {
        const ParamSpec* p = spec.find_param(given.name);
        if (!p) {
            out.error(given.key_where,
                      "block '" + entry.name + "' (" + spec.type + ") has no parameter '" +
                          given.name + "'",
                      known.empty() ? "this block type takes no parameters"
                                    : suggestion(given.name, known));
            continue;
        }
        if (std::string problem = type_problem(*p, given.value); !problem.empty()) {
            out.error(given.value.where(),
                      entry.name + "." + p->name + " " + problem + ", not " +
                          Value::kind_name(given.value.kind()) + " (" + given.value.to_toml() + ")",
                      kind_hint(p->type));
            continue;
        }
        check_limits(*p, given.value, entry.name, out);
        if (!p->choices.empty() && given.value.is_string()) {
            const std::string& s = given.value.as_string();
            bool ok = false;
            for (const std::string& c : p->choices) ok = ok || c == s;
            if (!ok) {
                std::string list;
                for (const std::string& c : p->choices) list += (list.empty() ? "" : ", ") + c;
                const std::string near = nearest_name(s, p->choices);
                out.error(given.value.where(),
                          entry.name + "." + p->name + " = \"" + s + "\" is not one of: " + list,
                          near.empty() ? "" : "did you mean '" + near + "'?");
            }
        }
        Value value = given.value;
        if (p->type == ParamType::input_path || p->type == ParamType::output_path)
            value = resolve_path(*p, entry, given, value, bases, out);
        if (p->type == ParamType::input_path_list) {
            Value::Array files;
            for (const Value& file : value.as_array())
                files.push_back(resolve_path(*p, entry, given, file, bases, out));
            value = Value(std::move(files), value.where());
        }
        bool duplicate = false;
        for (auto& [k, v] : values)
            if (k == p->name) {
                v = value;
                duplicate = true;
            }
        if (!duplicate) values.emplace_back(p->name, std::move(value));
    }

    ResolvedParameters resolved;
    for (const ParamSpec& p : spec.params) {
        bool given = false;
        for (const auto& [k, _] : values) given = given || k == p.name;
        if (given) continue;
        if (p.required) {
            out.error(entry.where,
                      "block '" + entry.name + "' (" + spec.type + ") needs parameter '" + p.name +
                          "'",
                      "add " + p.name + " = ...  (" + p.doc + ")");
        } else if (p.default_value) {
            Value v = *p.default_value;
            if (p.type == ParamType::output_path && v.is_string() &&
                fs::path(v.as_string()).is_relative())
                v = Value((bases.output_dir / v.as_string()).lexically_normal().string());
            values.emplace_back(p.name, std::move(v));
            resolved.defaulted.push_back(p.name);
        }
    }
    if (out.size() != errors_before) return std::nullopt;
    resolved.params = Parameters(std::move(values), entry.where);
    return resolved;
}

} // namespace sensorflow::runtime
