// Models in graph files. A model is a table:
//
//     default_initial_variance = 1e6            # optional: P0 of non-stationary states
//     signal = [ { type = "ramp", name = "ramp", per_sample = true, initial = [0, 10] } ]
//     noise  = [ { type = "gauss_markov", name = "gm", tau_s = 20.0, sigma = 0.05 },
//                { type = "white", variance = 0.1 } ]
//     channels = [ { name = "x", components = ["ramp", "gm", "white"] } ]   # optional
//
// docs/models.md lists every component type and parameter. model_from_value() reads it (every
// mistake a ConfigError at the offending value, with the nearest known name for misspellings);
// to_value() / to_toml() write a Model back in the same syntax, so identification sinks can write
// what estimator blocks and simulator sources read.
#pragma once

#include "sensorflow/estimation/components/arma.hpp"
#include "sensorflow/estimation/components/continuous_state_space.hpp"
#include "sensorflow/estimation/components/gauss_markov.hpp"
#include "sensorflow/estimation/components/integrated_random_walk.hpp"
#include "sensorflow/estimation/components/matrix_values.hpp"
#include "sensorflow/estimation/components/polynomial_trend.hpp"
#include "sensorflow/estimation/components/random_constant.hpp"
#include "sensorflow/estimation/components/random_walk.hpp"
#include "sensorflow/estimation/components/raw_state_space.hpp"
#include "sensorflow/estimation/components/sinusoid.hpp"
#include "sensorflow/estimation/components/white_noise.hpp"
#include "sensorflow/estimation/model.hpp"
#include "sensorflow/estimation/nearest_name.hpp"

#include <complex>
#include <functional>
#include <initializer_list>
#include <set>

namespace sensorflow::estimation {

namespace detail {

/// Reads one component table: remembers which keys were read so that the rest can be reported
/// as unknown, and locates every error at the value concerned.
class ComponentReader {
public:
    ComponentReader(const Value& table, std::string type, std::vector<std::string> allowed)
        : table_(table)
        , type_(std::move(type))
        , allowed_(std::move(allowed)) {
        for (const char* common :
             {"type", "name", "initial", "initial_variance", "initial_covariance"})
            allowed_.emplace_back(common);
        for (const auto& [key, value] : table.as_table())
            if (std::find(allowed_.begin(), allowed_.end(), key) == allowed_.end())
                throw ConfigError("unknown parameter '" + key + "' for a " + type_ + " component",
                                  value.where(), did_you_mean(key, allowed_));
    }
    const Value* find(std::string_view key) const { return table_.find(key); }
    bool has(std::string_view key) const { return find(key) != nullptr; }
    const Value& at(std::string_view key) const {
        if (const Value* v = find(key)) return *v;
        throw ConfigError("a " + type_ + " component needs '" + std::string(key) + "'",
                          table_.where(), "add " + std::string(key) + " = ... to it");
    }
    double real(std::string_view key) const { return at(key).as_real(); }
    /// A real that must satisfy `ok`, else ConfigError at the value saying `requirement`.
    double checked(std::string_view key, bool (*ok)(double), const char* requirement) const {
        const double v = real(key);
        if (!std::isfinite(v) || !ok(v))
            throw ConfigError(std::string(key) + " must be " + requirement + " (got " +
                                  at(key).to_toml() + ")",
                              at(key).where());
        return v;
    }
    double positive(std::string_view key) const {
        return checked(
            key, [](double v) { return v > 0.0; }, "> 0");
    }
    double non_negative(std::string_view key) const {
        return checked(
            key, [](double v) { return v >= 0.0; }, ">= 0");
    }
    /// Exactly one of the alternatives must be present; returns its index.
    std::size_t one_of(std::initializer_list<const char*> keys) const {
        std::size_t found = keys.size(), index = 0;
        std::string all;
        for (const char* k : keys) {
            all += std::string(all.empty() ? "" : " or ") + k;
            if (has(k)) {
                if (found != keys.size())
                    throw ConfigError("a " + type_ + " component takes " + all + ", not several",
                                      at(k).where());
                found = index;
            }
            ++index;
        }
        if (found == keys.size())
            throw ConfigError("a " + type_ + " component needs one of " + all, table_.where());
        return found;
    }
    void forbid_with(const char* key, const char* other) const {
        if (has(key) && has(other))
            throw ConfigError(std::string(key) + " does not go with " + other, at(key).where());
    }
    const Value& table() const { return table_; }

private:
    const Value& table_;
    std::string type_;
    std::vector<std::string> allowed_;
};

inline std::vector<std::complex<double>> complex_list(const Value& v) {
    std::vector<std::complex<double>> out;
    for (const Value& x : v.as_array()) {
        if (x.is_number()) {
            out.emplace_back(x.as_real(), 0.0);
            continue;
        }
        const auto parts = x.as_reals();
        if (parts.size() != 2)
            throw ConfigError("a complex root is written [real, imaginary]", x.where(),
                              "give one root of each conjugate pair; its conjugate is added");
        out.emplace_back(parts[0], parts[1]);
    }
    return out;
}

inline void read_initial(const ComponentReader& r, Component& c) {
    InitialState init;
    if (const Value* v = r.find("initial")) init.mean = vector_from(*v);
    if (r.has("initial_variance")) init.variance = r.non_negative("initial_variance");
    if (const Value* v = r.find("initial_covariance")) init.covariance = matrix_from(*v);
    r.forbid_with("initial_variance", "initial_covariance");
    const Value* where =
        r.find("initial_covariance") ? r.find("initial_covariance") : r.find("initial");
    try {
        c.set_initial(std::move(init));
    } catch (const ConfigError& e) {
        throw ConfigError(e.what(), where ? where->where() : r.table().where(), e.hint());
    }
}

using ComponentMaker = std::unique_ptr<Component> (*)(const Value&);

struct ComponentType {
    const char* type;
    ComponentMaker make;
};

/// Boxes as the base type, so that every maker lambda has the same return type.
template <class C>
std::unique_ptr<Component> boxed(C c) {
    return std::make_unique<C>(std::move(c));
}

inline const std::vector<ComponentType>& component_types() {
    static const std::vector<ComponentType> types = {
        {"white",
         [](const Value& t) {
             ComponentReader r(t, "white", {"variance", "sigma"});
             const bool by_sigma = r.one_of({"variance", "sigma"}) == 1;
             const double v =
                 by_sigma ? std::pow(r.non_negative("sigma"), 2) : r.non_negative("variance");
             if (r.has("initial") || r.has("initial_variance") || r.has("initial_covariance"))
                 throw ConfigError("white noise has no state, so no initial value", t.where());
             return boxed(WhiteNoise(v));
         }},
        {"random_constant",
         [](const Value& t) {
             ComponentReader r(t, "random_constant", {});
             auto c = boxed(RandomConstant());
             read_initial(r, *c);
             return c;
         }},
        {"random_walk",
         [](const Value& t) {
             ComponentReader r(t, "random_walk", {"variance_per_step", "q"});
             std::unique_ptr<Component> c =
                 r.one_of({"variance_per_step", "q"}) == 0
                     ? boxed(RandomWalk::per_step(r.non_negative("variance_per_step")))
                     : boxed(RandomWalk::density(r.non_negative("q")));
             read_initial(r, *c);
             return c;
         }},
        {"integrated_random_walk",
         [](const Value& t) {
             ComponentReader r(t, "integrated_random_walk", {"sigma", "q"});
             std::unique_ptr<Component> c =
                 r.one_of({"sigma", "q"}) == 0
                     ? boxed(IntegratedRandomWalk::paper(r.non_negative("sigma")))
                     : boxed(IntegratedRandomWalk::continuous(r.non_negative("q")));
             read_initial(r, *c);
             return c;
         }},
        {"ramp",
         [](const Value& t) {
             ComponentReader r(t, "ramp", {"q", "per_sample"});
             auto c =
                 boxed(PolynomialTrend::ramp(r.has("q") ? r.non_negative("q") : 0.0,
                                             r.has("per_sample") && r.at("per_sample").as_bool()));
             read_initial(r, *c);
             return c;
         }},
        {"polynomial",
         [](const Value& t) {
             ComponentReader r(t, "polynomial", {"order", "q", "per_sample"});
             const std::int64_t order = r.at("order").as_integer();
             if (order < 0 || order > 8)
                 throw ConfigError("order must be within 0..8 (got " + std::to_string(order) + ")",
                                   r.at("order").where());
             auto c = boxed(PolynomialTrend(static_cast<int>(order),
                                            r.has("q") ? r.non_negative("q") : 0.0,
                                            r.has("per_sample") && r.at("per_sample").as_bool()));
             read_initial(r, *c);
             return c;
         }},
        {"gauss_markov",
         [](const Value& t) {
             ComponentReader r(t, "gauss_markov", {"alpha", "w_variance", "tau_s", "sigma"});
             std::unique_ptr<Component> c;
             if (r.one_of({"alpha", "tau_s"}) == 0) {
                 r.forbid_with("sigma", "alpha");
                 c = boxed(
                     GaussMarkov::paper(r.positive("alpha"),
                                        r.has("w_variance") ? r.non_negative("w_variance") : 1.0));
             } else {
                 r.forbid_with("w_variance", "tau_s");
                 c = boxed(GaussMarkov::physical(r.positive("tau_s"), r.non_negative("sigma")));
             }
             read_initial(r, *c);
             return c;
         }},
        {"arma",
         [](const Value& t) {
             ComponentReader r(t, "arma",
                               {"ar", "ma", "poles", "zeros", "phi", "g", "variance", "sigma"});
             const bool by_sigma = r.one_of({"variance", "sigma"}) == 1;
             const double var =
                 by_sigma ? std::pow(r.non_negative("sigma"), 2) : r.non_negative("variance");
             std::unique_ptr<Component> c;
             const std::size_t form = r.one_of({"ar", "poles", "phi"});
             try {
                 if (form == 0) {
                     r.forbid_with("zeros", "ar");
                     r.forbid_with("g", "ar");
                     c = boxed(Arma::from_coefficients(
                         r.at("ar").as_reals(),
                         r.has("ma") ? r.at("ma").as_reals() : std::vector<double>{}, var));
                 } else if (form == 1) {
                     r.forbid_with("ma", "poles");
                     r.forbid_with("g", "poles");
                     c = boxed(Arma::from_poles_zeros(complex_list(r.at("poles")),
                                                      r.has("zeros")
                                                          ? complex_list(r.at("zeros"))
                                                          : std::vector<std::complex<double>>{},
                                                      var));
                 } else {
                     r.forbid_with("ma", "phi");
                     r.forbid_with("zeros", "phi");
                     c = boxed(Arma(matrix_from(r.at("phi")), vector_from(r.at("g")), var));
                 }
             } catch (const ConfigError& e) {
                 if (e.where().known()) throw;
                 const char* key = form == 0 ? "ar" : form == 1 ? "poles" : "phi";
                 throw ConfigError(e.what(), r.at(key).where(), e.hint());
             }
             read_initial(r, *c);
             return c;
         }},
        {"sinusoid",
         [](const Value& t) {
             ComponentReader r(t, "sinusoid",
                               {"frequency_hz", "phase_rad", "variance_per_step", "q"});
             r.forbid_with("variance_per_step", "q");
             Sinusoid::AmplitudeNoise noise;
             if (r.has("q")) noise = {r.non_negative("q"), true};
             if (r.has("variance_per_step")) noise = {r.non_negative("variance_per_step"), false};
             std::optional<double> phase;
             if (r.has("phase_rad")) phase = r.real("phase_rad");
             auto c = boxed(Sinusoid(r.non_negative("frequency_hz"), noise, phase));
             read_initial(r, *c);
             return c;
         }},
        {"raw",
         [](const Value& t) {
             ComponentReader r(t, "raw", {"phi", "q", "h", "states"});
             std::vector<std::string> names;
             if (const Value* s = r.find("states"))
                 for (const Value& v : s->as_array()) names.push_back(v.as_string());
             std::unique_ptr<Component> c;
             try {
                 c = boxed(RawStateSpace(matrix_from(r.at("phi")), matrix_from(r.at("q")),
                                         vector_from(r.at("h")).transpose(), names));
             } catch (const ConfigError& e) {
                 if (e.where().known()) throw;
                 const std::string what = e.what();
                 const char* key = what.find("raw q") != std::string::npos   ? "q"
                                   : what.find("raw h") != std::string::npos ? "h"
                                   : what.find("states") != std::string::npos && r.has("states")
                                       ? "states"
                                       : "phi";
                 throw ConfigError(what, r.at(key).where(), e.hint());
             }
             read_initial(r, *c);
             return c;
         }},
        {"continuous",
         [](const Value& t) {
             ComponentReader r(t, "continuous", {"f", "l", "qc", "h", "stationary"});
             const Matrix f = matrix_from(r.at("f"));
             const Matrix l =
                 r.has("l") ? matrix_from(r.at("l")) : Matrix::Identity(f.rows(), f.rows());
             std::unique_ptr<Component> c;
             try {
                 c = boxed(ContinuousStateSpace(
                     f, l, matrix_from(r.at("qc")), vector_from(r.at("h")).transpose(),
                     r.has("stationary") && r.at("stationary").as_bool()));
             } catch (const ConfigError& e) {
                 if (e.where().known()) throw;
                 throw ConfigError(e.what(), t.where(), e.hint());
             }
             read_initial(r, *c);
             return c;
         }},
    };
    return types;
}

} // namespace detail

/// The component types a model file may use.
inline std::vector<std::string> component_type_names() {
    std::vector<std::string> names;
    for (const auto& t : detail::component_types()) names.emplace_back(t.type);
    return names;
}

/// One component from its table ({ type = "...", name = "...", ... }).
inline std::unique_ptr<Component> component_from_value(const Value& table) {
    if (!table.is_table())
        throw ConfigError(
            "a model component is a table like { type = \"white\", variance = 0.01 }, found " +
                std::string(Value::kind_name(table.kind())),
            table.where());
    const std::string& type = table.at("type").as_string();
    for (const auto& t : detail::component_types()) {
        if (type != t.type) continue;
        std::unique_ptr<Component> c;
        try {
            c = t.make(table);
        } catch (const ConfigError& e) {
            if (e.where().known()) throw;
            throw ConfigError(e.what(), table.where(), e.hint());
        }
        if (const Value* name = table.find("name")) {
            if (name->as_string().empty())
                throw ConfigError("a component name must not be empty", name->where());
            c->set_name(name->as_string());
        }
        c->set_where(table.where());
        return c;
    }
    throw ConfigError("unknown model component type '" + type + "'", table.at("type").where(),
                      did_you_mean(type, component_type_names()));
}

/// A Model from a model table (keys: signal, noise, channels, default_initial_variance).
inline Model model_from_value(const Value& table) {
    static const std::vector<std::string> keys = {"signal", "noise", "channels",
                                                  "default_initial_variance"};
    Model model;
    model.set_where(table.where());
    for (const auto& [key, value] : table.as_table())
        if (std::find(keys.begin(), keys.end(), key) == keys.end())
            throw ConfigError("unknown model key '" + key + "'", value.where(),
                              did_you_mean(key, keys));
    if (const Value* v = table.find("default_initial_variance")) {
        const double d = v->as_real();
        if (!(d >= 0.0) || !std::isfinite(d))
            throw ConfigError("default_initial_variance must be a finite number >= 0", v->where());
        model.set_default_initial_variance(d);
    }
    for (const auto& [key, group] :
         {std::pair{"signal", Group::signal}, std::pair{"noise", Group::noise}})
        if (const Value* list = table.find(key))
            for (const Value& item : list->as_array())
                model.add(*component_from_value(item), group);
    if (model.component_count() == 0)
        throw ConfigError("the model has no component", table.where(),
                          "add signal = [ ... ] and/or noise = [ ... ]");
    if (const Value* list = table.find("channels")) {
        std::vector<Channel> channels;
        for (const Value& item : list->as_array()) {
            Channel c;
            c.where = item.where();
            for (const auto& [key, value] : item.as_table())
                if (key != "name" && key != "components")
                    throw ConfigError("unknown channel key '" + key + "'", value.where(),
                                      did_you_mean(key, {"name", "components"}));
            if (const Value* n = item.find("name")) c.name = n->as_string();
            for (const Value& name : item.at("components").as_array()) {
                model.component_index(name.as_string(), name.where());
                c.components.push_back(name.as_string());
            }
            channels.push_back(std::move(c));
        }
        if (channels.empty())
            throw ConfigError("channels must list at least one channel", list->where());
        model.set_channels(std::move(channels));
    }
    return model;
}

/// The model as a model table, in the syntax model_from_value() reads.
inline Value to_value(const Model& model) {
    Value::Table t;
    t.emplace_back("default_initial_variance", Value(model.default_initial_variance()));
    for (const auto& [key, group] :
         {std::pair{"signal", Group::signal}, std::pair{"noise", Group::noise}}) {
        Value::Array list;
        for (std::size_t i = 0; i < model.component_count(); ++i)
            if (model.group(i) == group) list.emplace_back(model.component(i).parameters());
        if (!list.empty()) t.emplace_back(key, Value(std::move(list)));
    }
    if (!model.channels().empty()) {
        Value::Array list;
        for (const Channel& c : model.channels()) {
            Value::Array names;
            for (const auto& n : c.components) names.emplace_back(n);
            list.emplace_back(
                Value::Table{{"name", Value(c.name)}, {"components", Value(std::move(names))}});
        }
        t.emplace_back("channels", Value(std::move(list)));
    }
    return Value(std::move(t));
}

/// The model as TOML key/value lines (one component per line), to put under a block's table.
inline std::string to_toml(const Model& model) {
    std::string out;
    const Value table = to_value(model); // named: the loop must not iterate a dead temporary
    for (const auto& [key, value] : table.as_table()) {
        if (!value.is_array()) {
            out += key + " = " + value.to_toml() + "\n";
            continue;
        }
        out += key + " = [\n";
        for (const Value& item : value.as_array()) out += "    " + item.to_toml() + ",\n";
        out += "]\n";
    }
    return out;
}

} // namespace sensorflow::estimation
