// The parameter files identification sinks write: `[blocks.<target_block>.<target_param>]` with
// a model in the docs/models.md syntax (`noise = [ { type = ... }, ... ]`), which a graph
// includes (`[graph] include = [...]` or `--include`) so that its estimator or model_source block
// reads it. Every model is parsed back with the estimation library's own parser and validated
// for the stream's sample period before anything is written: a file either holds a model the
// estimator accepts or does not exist.
#pragma once

#include <sensorflow/estimation/model_toml.hpp>
#include <sensorflow/sdk.hpp>

#include <cctype>
#include <cmath>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::identification {

inline bool bare_key(const std::string& s) {
    if (s.empty()) return false;
    for (unsigned char c : s)
        if (!std::isalnum(c) && c != '_' && c != '-') return false;
    return true;
}

/// Checks target_block / target_param parameters (ConfigError at them).
inline void check_target(const Parameters& p, const char* block_key, const char* param_key) {
    if (p.has(block_key) && !bare_key(p.string(block_key)))
        p.fail(block_key,
               "'" + p.string(block_key) + "' is not a block name (letters, digits, _ and -)");
    if (!bare_key(p.string(param_key)))
        p.fail(param_key,
               "'" + p.string(param_key) + "' is not a parameter name (letters, digits, _ and -)");
}

/// Opens `file` for the model file a sink writes at `path_key`, when given: it needs
/// target_block (ConfigError at the path otherwise), whose value goes to `target_block`; checked
/// writable now.
inline void open_model_output(const Parameters& p, const char* path_key,
                              std::optional<OutputFile>& file, std::string& target_block) {
    if (!p.has(path_key)) return;
    if (!p.has("target_block"))
        p.fail(path_key, "a model file needs target_block",
               "add target_block = \"<the estimator's instance name>\"");
    target_block = p.string("target_block");
    file.emplace();
    file->reset(p.string(path_key));
    OutputFile::check_writable(file->target(), p.where(path_key));
}

inline std::string real_text(double v) {
    return detail::format_real(v);
}

/// A component table { type = ..., name = ..., key = value, ... }.
struct ComponentText {
    Value::Table fields;
    ComponentText(std::string type, std::string name) {
        fields.emplace_back("type", Value(std::move(type)));
        fields.emplace_back("name", Value(std::move(name)));
    }
    ComponentText& real(std::string key, double v) {
        fields.emplace_back(std::move(key), Value(v));
        return *this;
    }
    ComponentText& reals(std::string key, const std::vector<double>& v) {
        Value::Array a;
        for (double x : v) a.emplace_back(x);
        fields.emplace_back(std::move(key), Value(std::move(a)));
        return *this;
    }
};

/// Throws ProcessingError when any number of the components is not finite, then parses the
/// model with estimation::model_from_value and validates it for dt (the estimator's checks).
inline Value checked_model(const std::vector<ComponentText>& noise, double dt,
                           const std::string& who) {
    Value::Array list;
    for (const ComponentText& c : noise) {
        for (const auto& [k, v] : c.fields) {
            auto bad = [&](double x) {
                if (!std::isfinite(x))
                    throw ProcessingError(who + ": the identified " + k + " of component '" +
                                          c.fields[1].second.as_string() +
                                          "' is not finite; no model written");
            };
            if (v.is_number()) bad(v.as_real());
            if (v.is_array())
                for (const Value& x : v.as_array()) bad(x.as_real());
        }
        list.emplace_back(c.fields);
    }
    if (list.empty())
        throw ProcessingError(who + ": the identified model has no component; no model written");
    Value model(Value::Table{{"noise", Value(std::move(list))}});
    try {
        estimation::Model m = estimation::model_from_value(model);
        m.validate(dt);
    } catch (const Error& e) {
        throw ProcessingError(who + ": the identified model is not usable (" + e.what() +
                              "); no model written");
    }
    return model;
}

/// The fragment's text: comment lines (each prefixed "# "), then the table.
inline std::string fragment_text(const std::vector<std::string>& comments,
                                 const std::string& target_block, const std::string& target_param,
                                 const Value& model) {
    std::string s;
    for (const auto& c : comments) s += "# " + c + "\n";
    s += "[blocks." + target_block + "." + target_param + "]\n";
    s += "noise = [\n";
    for (const Value& c : model.at("noise").as_array()) s += "    " + c.to_toml() + ",\n";
    s += "]\n";
    return s;
}

/// The fragment's text for a whole model table (signal, noise, channels...): comment lines,
/// then the table, one component per line.
inline std::string model_fragment_text(const std::vector<std::string>& comments,
                                       const std::string& target_block,
                                       const std::string& target_param, const Value& model) {
    std::string s;
    for (const auto& c : comments) s += "# " + c + "\n";
    s += "[blocks." + target_block + "." + target_param + "]\n";
    for (const auto& [key, value] : model.as_table()) {
        if (!value.is_array()) {
            s += key + " = " + value.to_toml() + "\n";
            continue;
        }
        s += key + " = [\n";
        for (const Value& c : value.as_array()) s += "    " + c.to_toml() + ",\n";
        s += "]\n";
    }
    return s;
}

} // namespace sensorflow::identification
