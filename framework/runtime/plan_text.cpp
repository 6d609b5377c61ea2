#include "runtime/plan_text.hpp"

#include "runtime/elementwise_fusion.hpp"
#include "runtime/missing_data.hpp"

// Boost.Graph's edge iterator trips GCC 12's -Wmaybe-uninitialized once inlined at -O2 (a false
// positive inside boost::optional); it is not our code, so the warning is silenced for this file.
#pragma GCC diagnostic ignored "-Wmaybe-uninitialized"

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/graphviz.hpp>

#include <iomanip>

namespace sensorflow::runtime {

namespace {

std::string stream_text(const StreamInfo& s) {
    std::string text = detail::format_real(s.sample_rate_hz) + " Hz";
    if (!s.is_uniform()) text += " (irregular, nominal)";
    text += s.unit.empty() ? ", no unit" : ", " + s.unit;
    if (s.length) text += ", " + std::to_string(*s.length) + " samples";
    return text;
}

// A Graphviz quoted string's content: quotes and backslashes escaped, control characters dropped
// (a unit or name from a graph file may hold any of them).
std::string dot_escaped(const std::string& text) {
    std::string out;
    for (char c : text) {
        if (c == '"' || c == '\\') out += '\\';
        if (static_cast<unsigned char>(c) >= 0x20) out += c;
    }
    return out;
}

std::string channels_text(std::size_t channels) {
    return channels == any_channels ? "any number of channels"
                                    : std::to_string(channels) + " channels";
}

std::string first_line(const std::string& doc) {
    return doc.substr(0, doc.find('\n'));
}

} // namespace

void print_plan(const Plan& plan, std::ostream& out) {
    out << "graph " << plan.document.file.string();
    if (!plan.document.name.empty()) out << " (" << plan.document.name << ")";
    out << "\nchunk size: " << plan.chunk_size << " samples\n";
    out << "execution order:\n";
    for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
        const PlannedBlock& b = plan.blocks[i];
        out << "  " << (i + 1) << ". " << b.name << " (" << b.spec().type << ")";
        if (b.lanes > 1 && b.lane == 0) out << ", applied per channel: " << b.lanes << " instances";
        out << "\n";
        if (b.lane > 0) { // the instances differ only in their channel
            for (std::size_t p = 0; p < b.input_edges.size(); ++p) {
                if (!b.input_edges[p]) continue;
                const PlannedEdge& e = plan.edges[*b.input_edges[p]];
                const PlannedBlock& from = plan.blocks[e.from_block];
                out << "       in  " << b.input_ports[p].name << " <- " << from.name << "."
                    << from.output_ports[e.from_port].name << "\n";
            }
            const PlannedBlock& first = plan.blocks[i - b.lane];
            for (const auto& [name, value] : b.params.all())
                for (const auto& [first_name, first_value] : first.params.all())
                    if (name == first_name && value.to_toml() != first_value.to_toml())
                        out << "       " << name << " = " << value.to_toml() << "\n";
            out << "       as " << first.name << " otherwise\n";
            continue;
        }
        for (std::size_t p = 0; p < b.input_edges.size(); ++p) {
            if (!b.input_edges[p]) {
                out << "       in  " << b.input_ports[p].name << ": not connected\n";
                continue;
            }
            const PlannedEdge& e = plan.edges[*b.input_edges[p]];
            const PlannedBlock& from = plan.blocks[e.from_block];
            out << "       in  " << b.input_ports[p].name << " <- " << from.name << "."
                << from.output_ports[e.from_port].name << "  [" << stream_text(b.inputs[p])
                << "]\n";
        }
        for (std::size_t p = 0; p < b.outputs.size(); ++p)
            out << "       out " << b.output_ports[p].name << "  [" << stream_text(b.outputs[p])
                << "]\n";
        if (b.rate.interpolation != 1 || b.rate.decimation != 1)
            out << "       rate x" << b.rate.interpolation << "/" << b.rate.decimation << "\n";
        for (const auto& [name, value] : b.params.all()) {
            const bool defaulted =
                std::find(b.defaulted.begin(), b.defaulted.end(), name) != b.defaulted.end();
            out << "       " << name << " = " << value.to_toml()
                << (defaulted ? "   (default)" : "") << "\n";
        }
        if (!b.input_ports.empty())
            out << "       missing samples: " << missing_policy_name(b.missing_policy) << ": "
                << missing_policy_text(b.spec(), b.missing_policy) << "\n";
        for (const std::string& line : b.block->summary()) out << "       " << line << "\n";
    }
    if (plan.fuse)
        for (const FusedChain& chain : find_fusable_chains(plan))
            out << "fused into one pass (--no-fuse runs them apart): " << chain_text(plan, chain)
                << "\n";
    if (plan.strict_missing) out << "strict: any missing sample in any stream fails the run\n";
}

void print_block_list(const PluginRegistry& registry, std::ostream& out) {
    std::size_t width = 0;
    for (const auto& [type, _] : registry.blocks()) width = std::max(width, type.size());
    for (const auto& [type, block] : registry.blocks())
        out << "  " << std::left << std::setw(static_cast<int>(width) + 2) << type
            << first_line(block.spec.doc) << "\n";
}

void print_block_spec(const RegisteredBlock& block, std::ostream& out) {
    const BlockSpec& s = block.spec;
    out << s.type << " — " << s.doc << "\n";
    out << "plugin: " << block.file.string() << "\n";
    auto ports = [&](const char* title, const std::vector<PortSpec>& list) {
        out << title << ":";
        if (list.empty()) out << " none";
        out << "\n";
        for (const PortSpec& p : list) {
            out << "  " << p.name;
            if (!p.unit.empty()) out << " [" << p.unit << "]";
            if (p.optional) out << " (optional)";
            if (p.channels != 1) out << " (" << channels_text(p.channels) << ")";
            out << ": " << p.doc << "\n";
        }
    };
    if (!s.input_ports_param.empty())
        out << "inputs: one per entry of '" << s.input_ports_param << "': " << s.ports_param_doc
            << (s.ports_param_channels != 1 ? " (" + channels_text(s.ports_param_channels) + ")"
                                            : "")
            << "\n";
    else
        ports("inputs", s.inputs);
    if (!s.output_ports_param.empty())
        out << "outputs: one per entry of '" << s.output_ports_param << "': " << s.ports_param_doc
            << "\n";
    else
        ports("outputs", s.outputs);
    if (!s.output_groups_param.empty())
        out << "outputs: also one per key of '" << s.output_groups_param
            << "', a multichannel stream of the columns it lists\n";
    if (s.per_channel() && s.kind() != BlockKind::source)
        out << "applied per channel: on a multichannel stream, one instance per channel\n";
    if (s.changes_rate) out << "changes the sample rate by an integer ratio\n";
    if (s.needs_uniform_rate) out << "needs uniformly sampled input\n";
    if (s.kind() != BlockKind::source)
        out << "missing samples: " << missing_policy_name(s.missing.policy) << ": "
            << missing_policy_text(s, s.missing.policy)
            << " (on_missing = \"hold\" or \"fail\" chooses the runtime's policies)\n";
    if (s.production == Production::variable && !s.inputs.empty())
        out << "emits a variable number of samples (may emit after the end of its input)\n";
    out << "parameters:";
    if (s.params.empty()) out << " none";
    out << "\n";
    for (const ParamSpec& p : s.params) {
        out << "  " << p.name << " (" << param_type_name(p.type);
        if (!p.unit.empty()) out << ", " << p.unit;
        out << ")";
        if (p.required)
            out << " required";
        else if (p.default_value)
            out << " = " << p.default_value->to_toml();
        else
            out << " optional";
        out << "\n      " << p.doc << "\n";
        if (std::string limits = p.limits_text(); !limits.empty())
            out << "      limits: " << limits << "\n";
        if (!p.choices.empty()) {
            out << "      one of:";
            for (const std::string& c : p.choices) out << " " << c;
            out << "\n";
        }
    }
}

void write_dot(const Plan& plan, std::ostream& out) {
    using Graph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;
    Graph g(plan.blocks.size());
    std::vector<std::string> edge_labels;
    for (const PlannedEdge& e : plan.edges) {
        boost::add_edge(e.from_block, e.to_block, g);
        const StreamInfo& s = plan.blocks[e.from_block].outputs[e.from_port];
        edge_labels.push_back(dot_escaped(plan.blocks[e.from_block].output_ports[e.from_port].name +
                                          " -> " +
                                          plan.blocks[e.to_block].input_ports[e.to_port].name) +
                              "\\n" + detail::format_real(s.sample_rate_hz) + " Hz" +
                              (s.unit.empty() ? "" : " " + dot_escaped(s.unit)));
    }
    auto vertex_writer = [&](std::ostream& os, std::size_t v) {
        os << "[label=\"" << dot_escaped(plan.blocks[v].name) << "\\n("
           << dot_escaped(plan.blocks[v].spec().type) << ")\", shape=box]";
    };
    std::map<std::pair<std::size_t, std::size_t>, std::vector<std::size_t>> by_pair;
    auto edge_writer = [&](std::ostream& os, const Graph::edge_descriptor& e) {
        // Edges come back in insertion order per vertex pair.
        auto key = std::make_pair(boost::source(e, g), boost::target(e, g));
        auto& used = by_pair[key];
        for (std::size_t i = 0; i < plan.edges.size(); ++i)
            if (plan.edges[i].from_block == key.first && plan.edges[i].to_block == key.second &&
                std::find(used.begin(), used.end(), i) == used.end()) {
                used.push_back(i);
                os << "[label=\"" << edge_labels[i] << "\"]";
                return;
            }
    };
    boost::write_graphviz(out, g, vertex_writer, edge_writer);
}

} // namespace sensorflow::runtime
