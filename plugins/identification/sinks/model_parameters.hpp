// Free parameters of a model in the docs/models.md syntax, addressed as `component.key` or
// `component.key[i]` (the component by its `name`, or by the name the estimation library gives
// an unnamed one: its type, then type_2, ...): read from the model table, and written back into
// a copy of it. The maximum-likelihood fit works on an unconstrained copy of each: the logarithm
// of the parameters that must be positive (variances, sigmas, densities, time constants), the
// value itself for the others (ARMA coefficients: a non-stationary trial is rejected by the
// filter and the optimiser steps back).
#pragma once

#include <sensorflow/estimation/nearest_name.hpp>
#include <sensorflow/sdk.hpp>

#include <algorithm>
#include <cmath>
#include <map>
#include <string>
#include <vector>

namespace sensorflow::identification {

struct FreeParameter {
    std::string address; ///< as written: "rrw.q", "offset.ar[1]"
    std::string component, key;
    int index = -1; ///< element of an array parameter, -1 for a number
    bool positive = false;
    double start = 0.0;
    SourceLocation where;

    double from_unconstrained(double u) const { return positive ? std::exp(u) : u; }
    double to_unconstrained(double v) const { return positive ? std::log(v) : v; }
};

namespace detail_model_parameters {

inline bool positive_key(const std::string& key) {
    static const char* keys[] = {"variance", "sigma",      "q",     "variance_per_step",
                                 "tau_s",    "w_variance", "alpha", "frequency_hz"};
    return std::any_of(std::begin(keys), std::end(keys), [&](const char* k) { return key == k; });
}

// Component tables of both groups with the names the estimation library gives them.
inline std::vector<std::pair<std::string, const Value*>> named_components(const Value& model) {
    std::vector<std::pair<std::string, const Value*>> out;
    std::map<std::string, int> taken;
    for (const char* group : {"signal", "noise"}) {
        const Value* list = model.find(group);
        if (!list || !list->is_array()) continue;
        for (const Value& c : list->as_array()) {
            std::string name;
            if (const Value* n = c.find("name")) name = n->as_string();
            out.emplace_back(name, &c);
        }
    }
    for (auto& [name, c] : out)
        if (!name.empty()) taken[name] = 1;
    for (auto& [name, c] : out) {
        if (!name.empty()) continue;
        const std::string type = c->find("type") ? c->at("type").as_string() : "component";
        name = type;
        for (int i = 2; taken.count(name); ++i) name = type + "_" + std::to_string(i);
        taken[name] = 1;
    }
    return out;
}

} // namespace detail_model_parameters

/// Parses `address` against `model`; ConfigError at `where` naming what exists.
inline FreeParameter free_parameter(const Value& model, const std::string& address,
                                    const SourceLocation& where) {
    FreeParameter f;
    f.address = address;
    f.where = where;
    const auto dot = address.find('.');
    if (dot == std::string::npos || dot == 0 || dot + 1 == address.size())
        throw ConfigError("free parameter '" + address + "' is not component.key", where,
                          "e.g. \"rrw.q\", \"bias.tau_s\" or \"offset.ar[0]\"");
    f.component = address.substr(0, dot);
    f.key = address.substr(dot + 1);
    if (const auto open = f.key.find('['); open != std::string::npos) {
        const auto close = f.key.find(']', open);
        try {
            f.index = std::stoi(f.key.substr(open + 1, close - open - 1));
        } catch (const std::exception&) {
            f.index = -2;
        }
        if (close != f.key.size() - 1 || f.index < 0)
            throw ConfigError("free parameter '" + address + "': bad element index", where,
                              "write key[i], i = 0, 1, ...");
        f.key = f.key.substr(0, open);
    }
    const auto components = detail_model_parameters::named_components(model);
    std::vector<std::string> names;
    const Value* table = nullptr;
    for (const auto& [name, c] : components) {
        names.push_back(name);
        if (name == f.component) table = c;
    }
    if (!table)
        throw ConfigError("free parameter '" + address + "': the model has no component '" +
                              f.component + "'",
                          where, estimation::did_you_mean(f.component, names));
    const Value* v = table->find(f.key);
    if (!v) {
        std::vector<std::string> keys;
        for (const auto& [k, x] : table->as_table())
            if (x.is_number() || x.is_array()) keys.push_back(k);
        throw ConfigError("free parameter '" + address + "': component '" + f.component +
                              "' has no parameter '" + f.key + "' written in the model",
                          where, estimation::did_you_mean(f.key, keys));
    }
    if (f.index >= 0) {
        if (!v->is_array() || static_cast<std::size_t>(f.index) >= v->as_array().size() ||
            !v->as_array()[static_cast<std::size_t>(f.index)].is_number())
            throw ConfigError("free parameter '" + address + "': '" + f.key +
                                  "' has no number at index " + std::to_string(f.index),
                              where);
        f.start = v->as_array()[static_cast<std::size_t>(f.index)].as_real();
    } else {
        if (!v->is_number())
            throw ConfigError("free parameter '" + address + "' is not a number in the model",
                              where, "address an array's element as key[i]");
        f.start = v->as_real();
        f.positive = detail_model_parameters::positive_key(f.key);
        if (f.positive && !(f.start > 0.0))
            throw ConfigError("free parameter '" + address + "' must start above 0 (it is " +
                                  detail::format_real(f.start) + ")",
                              where, "start it from an estimate, e.g. the allan sink's model");
    }
    return f;
}

/// The addresses of every positive parameter (variance, sigma, q, tau_s...) written in the
/// model's noise components: what `free = ["all"]` estimates.
inline std::vector<std::string> positive_parameters(const Value& model) {
    std::vector<std::string> out;
    const Value* noise = model.find("noise");
    for (const auto& [name, c] : detail_model_parameters::named_components(model)) {
        bool in_noise = false;
        if (noise && noise->is_array())
            for (const Value& item : noise->as_array()) in_noise = in_noise || &item == c;
        if (!in_noise) continue;
        for (const auto& [key, v] : c->as_table())
            if (v.is_number() && detail_model_parameters::positive_key(key))
                out.push_back(name + "." + key);
    }
    return out;
}

/// A copy of `model` with `parameter` set to `value`.
inline Value with_parameter(const Value& model, const FreeParameter& parameter, double value) {
    const auto components = detail_model_parameters::named_components(model);
    const Value* target = nullptr;
    for (const auto& [name, c] : components)
        if (name == parameter.component) target = c;
    Value::Table top;
    for (const auto& [group, list] : model.as_table()) {
        if ((group != "signal" && group != "noise") || !list.is_array()) {
            top.emplace_back(group, list);
            continue;
        }
        Value::Array items;
        for (const Value& c : list.as_array()) {
            if (&c != target) {
                items.push_back(c);
                continue;
            }
            Value::Table fields;
            for (const auto& [k, v] : c.as_table()) {
                if (k != parameter.key) {
                    fields.emplace_back(k, v);
                } else if (parameter.index < 0) {
                    fields.emplace_back(k, Value(value, v.where()));
                } else {
                    Value::Array a = v.as_array();
                    a[static_cast<std::size_t>(parameter.index)] = Value(value, v.where());
                    fields.emplace_back(k, Value(std::move(a), v.where()));
                }
            }
            items.emplace_back(std::move(fields), c.where());
        }
        top.emplace_back(group, Value(std::move(items), list.where()));
    }
    return Value(std::move(top), model.where());
}

} // namespace sensorflow::identification
