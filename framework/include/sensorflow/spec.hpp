// A block's declaration: type name, documentation, ports and parameters, written once next to the
// block's code. The runtime derives from it the graph-file validation, `sensorflow blocks`,
// `sensorflow describe TYPE` and the error messages, so none of these can drift from the code.
//
//   static sensorflow::BlockSpec spec() {
//       using namespace sensorflow;
//       return BlockSpec("gain", "Multiplies the input by a constant factor.")
//           .input("in", "signal")
//           .output("out", "signal times k")
//           .param(ParamSpec::real("k", "the factor").default_to(1.0));
//   }
#pragma once

#include "sensorflow/missing.hpp"
#include "sensorflow/value.hpp"

#include <cstddef>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow {

enum class ParamType {
    boolean,
    integer,
    real,
    string,
    real_list,   ///< [1.0, 2.0]; a lone number is accepted as a list of one
    string_list, ///< ["a", "b"]
    real_matrix, ///< [[1, 0], [0, 1]]
    table,       ///< nested table, read by the block through Value (e.g. a model)
    input_path,  ///< a file to read: relative to the graph file's folder (or, from --set, the cwd)
    output_path, ///< a file to write: relative to the run's output folder
                 ///< (in both, `{channel}` stands for the channel of a block applied per channel;
                 ///< such a block's output file without it gets ".CHANNEL" before its extension)
    any,         ///< anything; the block checks it
    input_path_list, ///< files read one after the other, ["a.csv", "b.csv"]: each as input_path
};

const char* param_type_name(ParamType type);

struct ParamSpec {
    std::string name;
    std::string doc;
    ParamType type = ParamType::real;
    std::string unit;                  ///< physical unit of the value, for docs ("Hz", "s")
    std::optional<Value> default_value; ///< absent and not required: the block sees no value
    bool required = false;
    std::optional<double> min, max;     ///< numeric limits (also on list elements)
    bool min_exclusive = false, max_exclusive = false;
    std::vector<std::string> choices; ///< allowed strings, when the parameter is an enumeration

    static ParamSpec boolean(std::string name, std::string doc) { return make(name, doc, ParamType::boolean); }
    static ParamSpec integer(std::string name, std::string doc) { return make(name, doc, ParamType::integer); }
    static ParamSpec real(std::string name, std::string doc) { return make(name, doc, ParamType::real); }
    static ParamSpec string(std::string name, std::string doc) { return make(name, doc, ParamType::string); }
    static ParamSpec reals(std::string name, std::string doc) { return make(name, doc, ParamType::real_list); }
    static ParamSpec strings(std::string name, std::string doc) { return make(name, doc, ParamType::string_list); }
    static ParamSpec matrix(std::string name, std::string doc) { return make(name, doc, ParamType::real_matrix); }
    static ParamSpec table(std::string name, std::string doc) { return make(name, doc, ParamType::table); }
    static ParamSpec input_file(std::string name, std::string doc) { return make(name, doc, ParamType::input_path); }
    static ParamSpec output_file(std::string name, std::string doc) { return make(name, doc, ParamType::output_path); }
    static ParamSpec input_files(std::string name, std::string doc) { return make(name, doc, ParamType::input_path_list); }
    static ParamSpec any(std::string name, std::string doc) { return make(name, doc, ParamType::any); }

    ParamSpec&& default_to(Value v) && { default_value = std::move(v); return std::move(*this); }
    ParamSpec&& require() && { required = true; return std::move(*this); }
    ParamSpec&& in_unit(std::string u) && { unit = std::move(u); return std::move(*this); }
    ParamSpec&& at_least(double v) && { min = v; min_exclusive = false; return std::move(*this); }
    ParamSpec&& above(double v) && { min = v; min_exclusive = true; return std::move(*this); }
    ParamSpec&& at_most(double v) && { max = v; max_exclusive = false; return std::move(*this); }
    ParamSpec&& below(double v) && { max = v; max_exclusive = true; return std::move(*this); }
    ParamSpec&& one_of(std::vector<std::string> c) && { choices = std::move(c); return std::move(*this); }

    /// "0 < x <= 10", "x >= 1", or "" without limits.
    std::string limits_text() const;

private:
    static ParamSpec make(std::string& name, std::string& doc, ParamType type) {
        ParamSpec p;
        p.name = std::move(name);
        p.doc = std::move(doc);
        p.type = type;
        return p;
    }
};

/// In a file parameter of a block applied per channel: the channel's name.
inline constexpr std::string_view channel_placeholder = "{channel}";

/// A port's channel count for PortSpec::channels: any number, which the block reads in start().
inline constexpr std::size_t any_channels = 0;

/// A port. A stream carries one or more channels per sample (a 3-axis gyro: x, y, z), all at one
/// rate and timing. A block whose ports are all scalar (channels = 1) is applied per channel: given
/// a C-channel stream, the runtime runs C instances of it, one per channel, and gathers their
/// outputs into C-channel streams (scalar inputs beside it are shared by all C). A block with any
/// vector port (channels != 1) sees the channels itself (StartContext::input_channels,
/// ProcessContext::in(port, channel)), and a count that differs from its ports' is an error at
/// the connection.
struct PortSpec {
    std::string name;
    std::string doc;
    std::string unit;         ///< unit an input requires ("degC"); empty accepts any unit
    bool optional = false;    ///< an input that may stay unconnected
    std::size_t channels = 1; ///< channels per sample: 1, a fixed count, or any_channels
};

enum class BlockKind { source, transform, sink };

/// How many samples a block writes per call.
enum class Production {
    /// outputs = inputs x interpolation / decimation, every call (the runtime sizes the spans).
    /// Decimation keeps input samples 0, D, 2D, ... of the stream, so after n inputs in all the
    /// stream has ceil(n U / D) outputs; a call that brings the total from c to c + n inputs
    /// gets ceil((c + n) U / D) - ceil(c U / D) output samples and must write every one of them
    /// (debug and sanitizer builds check it and stop the run naming the block).
    fixed_ratio,
    /// the block says how many it wrote (ProcessContext::produce): sources, whole-record blocks
    /// that emit after the end of input, blocks that drop samples
    variable,
};

/// How a multi-input block sees its inputs.
enum class Alignment {
    aligned,    ///< equally long spans of equal-rate inputs; everything given is consumed
    independent ///< whatever each input has; the block says how much it used (consume)
};

class BlockSpec {
public:
    BlockSpec() = default;
    BlockSpec(std::string type, std::string doc) : type(std::move(type)), doc(std::move(doc)) {}

    std::string type; ///< the name used as `type = "..."` in graph files
    std::string doc;  ///< one line; further detail after a blank line
    std::vector<PortSpec> inputs;
    std::vector<PortSpec> outputs;
    std::vector<ParamSpec> params;
    Production production = Production::fixed_ratio;
    Alignment alignment = Alignment::aligned;
    /// When set, the output (input) ports are not the fixed list above but one port per string of
    /// this string-list parameter, in order: a CSV source's outputs are its column names.
    std::string output_ports_param, input_ports_param;
    std::string ports_param_doc; ///< doc given to every generated port
    std::size_t ports_param_channels = 1; ///< channels of every generated port
    /// When set, further output ports follow those above: one per key of this table parameter,
    /// whose value lists what the port's channels are (a CSV source's grouped columns). The block
    /// gives each its channel count with StartContext::set_output_channels.
    std::string output_groups_param;
    /// A source whose data arrive as they are measured (a pipe, a socket, a serial port): a call
    /// may produce nothing yet (it waits at most about 100 ms for data, so a stop request is seen
    /// soon), and a graph with one is live (StartContext::live).
    bool live = false;
    /// Writes its samples to standard output (stdout_sink): the command prints its figures to
    /// standard error instead, so the data stay clean.
    bool writes_stdout = false;
    bool changes_rate = false;     ///< may call StartContext::set_rate_change
    bool needs_uniform_rate = false; ///< refuses irregular (timestamped) input streams
    /// What the block does with missing (NaN) input samples (sensorflow/missing.hpp). Every block
    /// with inputs declares it; the runtime adds the parameter `on_missing` (this policy by
    /// default, or "hold" or "fail") and shows the declaration in `describe` and plans.
    MissingData missing;

    BlockSpec&& input(std::string name, std::string doc, std::string unit = {}) && {
        inputs.push_back({std::move(name), std::move(doc), std::move(unit), false});
        return std::move(*this);
    }
    BlockSpec&& optional_input(std::string name, std::string doc, std::string unit = {}) && {
        inputs.push_back({std::move(name), std::move(doc), std::move(unit), true});
        return std::move(*this);
    }
    BlockSpec&& output(std::string name, std::string doc) && {
        outputs.push_back({std::move(name), std::move(doc), {}, false});
        return std::move(*this);
    }
    /// An input of `channels` channels (or any_channels) per sample, e.g. a 3-axis rate.
    BlockSpec&& vector_input(std::string name, std::string doc, std::size_t channels,
                             std::string unit = {}) && {
        inputs.push_back({std::move(name), std::move(doc), std::move(unit), false, channels});
        return std::move(*this);
    }
    BlockSpec&& optional_vector_input(std::string name, std::string doc, std::size_t channels,
                                      std::string unit = {}) && {
        inputs.push_back({std::move(name), std::move(doc), std::move(unit), true, channels});
        return std::move(*this);
    }
    /// An output of `channels` channels; any_channels: as many as the block's first connected
    /// input of any_channels, unless start() sets another count (set_output_channels).
    BlockSpec&& vector_output(std::string name, std::string doc, std::size_t channels) && {
        outputs.push_back({std::move(name), std::move(doc), {}, false, channels});
        return std::move(*this);
    }
    BlockSpec&& param(ParamSpec p) && { params.push_back(std::move(p)); return std::move(*this); }
    BlockSpec&& variable_production() && { production = Production::variable; return std::move(*this); }
    BlockSpec&& independent_inputs() && {
        alignment = Alignment::independent;
        production = Production::variable;
        return std::move(*this);
    }
    BlockSpec&& outputs_named_by(std::string param, std::string port_doc) && {
        output_ports_param = std::move(param);
        ports_param_doc = std::move(port_doc);
        return std::move(*this);
    }
    BlockSpec&& inputs_named_by(std::string param, std::string port_doc) && {
        input_ports_param = std::move(param);
        ports_param_doc = std::move(port_doc);
        return std::move(*this);
    }
    /// The generated ports (outputs_named_by, inputs_named_by) take this channel count.
    BlockSpec&& named_ports_channels(std::size_t channels) && {
        ports_param_channels = channels;
        return std::move(*this);
    }
    BlockSpec&& output_groups_named_by(std::string param) && {
        output_groups_param = std::move(param);
        return std::move(*this);
    }
    BlockSpec&& live_source() && { live = true; return std::move(*this); }
    BlockSpec&& writes_standard_output() && { writes_stdout = true; return std::move(*this); }
    BlockSpec&& rate_changing() && { changes_rate = true; return std::move(*this); }
    BlockSpec&& uniform_rate_only() && { needs_uniform_rate = true; return std::move(*this); }
    BlockSpec&& on_missing(MissingPolicy policy, std::string what_it_does) && {
        missing = {policy, std::move(what_it_does)};
        return std::move(*this);
    }

    BlockKind kind() const {
        if (inputs.empty() && input_ports_param.empty()) return BlockKind::source;
        if (outputs.empty() && output_ports_param.empty()) return BlockKind::sink;
        return BlockKind::transform;
    }
    /// True when every port is scalar, so that the runtime applies the block per channel.
    bool per_channel() const {
        if (ports_param_channels != 1 || !output_groups_param.empty()) return false;
        for (const auto* list : {&inputs, &outputs})
            for (const PortSpec& p : *list)
                if (p.channels != 1) return false;
        return true;
    }
    const ParamSpec* find_param(std::string_view name) const {
        for (const auto& p : params)
            if (p.name == name) return &p;
        return nullptr;
    }
};

inline const char* param_type_name(ParamType type) {
    switch (type) {
    case ParamType::boolean: return "bool";
    case ParamType::integer: return "int";
    case ParamType::real: return "real";
    case ParamType::string: return "string";
    case ParamType::real_list: return "real list";
    case ParamType::string_list: return "string list";
    case ParamType::real_matrix: return "real matrix";
    case ParamType::table: return "table";
    case ParamType::input_path: return "input file";
    case ParamType::output_path: return "output file";
    case ParamType::any: return "any";
    case ParamType::input_path_list: return "input file list";
    }
    return "?";
}

inline std::string ParamSpec::limits_text() const {
    auto num = [](double v) { return detail::format_real(v); };
    std::string lo, hi;
    if (min) lo = num(*min) + (min_exclusive ? " < " : " <= ");
    if (max) hi = std::string(max_exclusive ? " < " : " <= ") + num(*max);
    if (lo.empty() && hi.empty()) return {};
    return lo + name + hi;
}

} // namespace sensorflow
