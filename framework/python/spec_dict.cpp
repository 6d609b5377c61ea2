#include "spec_dict.hpp"

#include <pybind11/stl.h>

namespace py = pybind11;

namespace sensorflow::python {

namespace {

const char* kind_name(BlockKind kind) {
    switch (kind) {
    case BlockKind::source:
        return "source";
    case BlockKind::transform:
        return "transform";
    case BlockKind::sink:
        return "sink";
    }
    return "?";
}

py::dict port_to_dict(const PortSpec& port) {
    py::dict d;
    d["name"] = port.name;
    d["doc"] = port.doc;
    d["unit"] = port.unit;
    d["optional"] = port.optional;
    // None: any number of channels, read by the block.
    d["channels"] = port.channels == any_channels ? py::object(py::none())
                                                  : py::object(py::int_(port.channels));
    return d;
}

py::list ports_to_list(const std::vector<PortSpec>& ports, const std::string& named_by) {
    py::list list;
    for (const PortSpec& p : ports) list.append(port_to_dict(p));
    if (!named_by.empty()) {
        py::dict d;
        d["named_by"] = named_by;
        list.append(d);
    }
    return list;
}

py::dict param_to_dict(const ParamSpec& p) {
    py::dict d;
    d["name"] = p.name;
    d["doc"] = p.doc;
    d["type"] = param_type_name(p.type);
    d["unit"] = p.unit;
    d["required"] = p.required;
    d["default"] = p.default_value ? value_to_python(*p.default_value) : py::object(py::none());
    d["min"] = p.min ? py::object(py::float_(*p.min)) : py::object(py::none());
    d["max"] = p.max ? py::object(py::float_(*p.max)) : py::object(py::none());
    d["min_exclusive"] = p.min_exclusive;
    d["max_exclusive"] = p.max_exclusive;
    d["limits"] = p.limits_text();
    d["choices"] = p.choices;
    return d;
}

std::string string_field(const py::dict& d, const char* key, const std::string& fallback = {}) {
    if (!d.contains(key) || d[key].is_none()) return fallback;
    return py::str(d[key]).cast<std::string>();
}

PortSpec port_from_python(const py::handle& item, bool input) {
    PortSpec port;
    if (py::isinstance<py::str>(item)) {
        port.name = item.cast<std::string>();
        return port;
    }
    if (!py::isinstance<py::dict>(item))
        throw py::value_error("a port is a name or a dict {name, doc, unit, optional}");
    const py::dict d = py::reinterpret_borrow<py::dict>(item);
    port.name = string_field(d, "name");
    if (port.name.empty()) throw py::value_error("a port needs a name");
    port.doc = string_field(d, "doc");
    port.unit = string_field(d, "unit");
    port.optional = input && d.contains("optional") && d["optional"].cast<bool>();
    return port;
}

ParamType param_type_from(const std::string& name) {
    for (ParamType t : {ParamType::boolean, ParamType::integer, ParamType::real, ParamType::string,
                        ParamType::real_list, ParamType::string_list})
        if (name == param_type_name(t)) return t;
    if (name == "float") return ParamType::real;
    if (name == "str") return ParamType::string;
    if (name == "reals") return ParamType::real_list;
    if (name == "strings") return ParamType::string_list;
    throw py::value_error("parameter type '" + name +
                          "': use one of real, int, bool, string, reals, strings");
}

} // namespace

Value value_from_python(const py::handle& o) {
    if (py::isinstance<py::bool_>(o)) return Value(o.cast<bool>());
    if (py::isinstance<py::int_>(o)) return Value(o.cast<std::int64_t>());
    if (py::isinstance<py::float_>(o)) return Value(o.cast<double>());
    if (py::isinstance<py::str>(o)) return Value(o.cast<std::string>());
    if (py::isinstance<py::dict>(o)) {
        Value::Table t;
        for (auto [k, v] : py::reinterpret_borrow<py::dict>(o))
            t.emplace_back(py::str(k).cast<std::string>(), value_from_python(v));
        return Value(std::move(t));
    }
    if (py::isinstance<py::list>(o) || py::isinstance<py::tuple>(o)) {
        Value::Array a;
        for (py::handle item : o) a.push_back(value_from_python(item));
        return Value(std::move(a));
    }
    // numpy scalars and anything else that converts to a number
    if (py::hasattr(o, "__float__")) return Value(o.cast<double>());
    throw py::type_error("cannot use a " + py::str(o.get_type()).cast<std::string>() +
                         " as a parameter value");
}

py::object value_to_python(const Value& v) {
    switch (v.kind()) {
    case Value::Kind::none:
        return py::none();
    case Value::Kind::boolean:
        return py::bool_(v.as_bool());
    case Value::Kind::integer:
        return py::int_(v.as_integer());
    case Value::Kind::real:
        return py::float_(v.as_real());
    case Value::Kind::string:
        return py::str(v.as_string());
    case Value::Kind::array: {
        py::list l;
        for (const Value& item : v.as_array()) l.append(value_to_python(item));
        return l;
    }
    case Value::Kind::table: {
        py::dict d;
        for (const auto& [k, item] : v.as_table()) d[py::str(k)] = value_to_python(item);
        return d;
    }
    }
    return py::none();
}

py::dict spec_to_dict(const runtime::RegisteredBlock& block) {
    const BlockSpec& s = block.spec;
    py::dict d;
    d["type"] = s.type;
    d["doc"] = s.doc;
    d["kind"] = kind_name(s.kind());
    d["inputs"] = ports_to_list(s.inputs, s.input_ports_param);
    d["outputs"] = ports_to_list(s.outputs, s.output_ports_param);
    py::list params;
    for (const ParamSpec& p : s.params) params.append(param_to_dict(p));
    d["parameters"] = params;
    py::dict missing;
    missing["policy"] = missing_policy_name(s.missing.policy);
    missing["doc"] = s.missing.doc;
    d["missing"] = missing;
    d["production"] = s.production == Production::fixed_ratio ? "fixed_ratio" : "variable";
    d["alignment"] = s.alignment == Alignment::aligned ? "aligned" : "independent";
    d["per_channel"] = s.per_channel();
    d["uniform_rate_only"] = s.needs_uniform_rate;
    d["plugin"] = block.file.string();
    return d;
}

BlockSpec spec_from_dict(const py::dict& d) {
    BlockSpec spec(string_field(d, "type"), string_field(d, "doc"));
    if (spec.type.empty()) throw py::value_error("spec: 'type' names the block type");
    if (spec.doc.empty()) throw py::value_error("spec: 'doc' says what the block does");
    if (d.contains("inputs"))
        for (py::handle item : d["inputs"]) spec.inputs.push_back(port_from_python(item, true));
    if (d.contains("outputs"))
        for (py::handle item : d["outputs"]) spec.outputs.push_back(port_from_python(item, false));
    if (d.contains("params")) {
        for (auto [key, item] : py::reinterpret_borrow<py::dict>(d["params"])) {
            const std::string name = py::str(key).cast<std::string>();
            const py::dict p = py::reinterpret_borrow<py::dict>(item);
            ParamSpec param;
            param.name = name;
            param.doc = string_field(p, "doc", name);
            param.type = param_type_from(string_field(p, "type", "real"));
            param.unit = string_field(p, "unit");
            if (p.contains("default") && !p["default"].is_none())
                param.default_value = value_from_python(p["default"]);
            param.required = p.contains("required") && p["required"].cast<bool>();
            if (p.contains("min") && !p["min"].is_none()) param.min = p["min"].cast<double>();
            if (p.contains("max") && !p["max"].is_none()) param.max = p["max"].cast<double>();
            if (p.contains("choices"))
                param.choices = p["choices"].cast<std::vector<std::string>>();
            spec.params.push_back(std::move(param));
        }
    }
    if (!spec.inputs.empty()) {
        std::string policy = "propagate", doc = "a missing input sample gives a missing output";
        if (d.contains("missing")) {
            const py::tuple m = py::tuple(d["missing"]);
            if (m.size() != 2)
                throw py::value_error("spec: 'missing' is (policy, what the block does)");
            policy = m[0].cast<std::string>();
            doc = m[1].cast<std::string>();
        }
        const auto parsed = parse_missing_policy(policy);
        if (!parsed || *parsed == MissingPolicy::hold || *parsed == MissingPolicy::fail ||
            *parsed == MissingPolicy::undeclared)
            throw py::value_error("spec: missing policy '" + policy +
                                  "': use propagate, restart, skip or bridge");
        spec.missing = {*parsed, doc};
    }
    return spec;
}

} // namespace sensorflow::python
