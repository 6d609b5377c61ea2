#include "runtime/plan.hpp"

#include "runtime/channel_suffix.hpp"
#include "runtime/context_access.hpp"
#include "runtime/missing_data.hpp"
#include "runtime/nearest_name.hpp"
#include "runtime/parameter_check.hpp"

#include <sensorflow/json.hpp>
#include <sensorflow/version.hpp>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <boost/graph/topological_sort.hpp>

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <deque>
#include <map>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {

using Digraph = boost::adjacency_list<boost::vecS, boost::vecS, boost::directedS>;

struct Candidate { // a block of the document, before ordering
    const BlockEntry* entry;
    const RegisteredBlock* registered;
    std::optional<ResolvedParameters> params;
    std::vector<PortSpec> inputs, outputs;
};

// Names that must be unique: the ports a parameter names (csv_sink's columns), and the files
// the blocks write (two sinks on one path: one result would be lost).
void check_unique_names(const std::vector<Candidate>& candidates, Diagnostics& out) {
    std::map<std::string, std::pair<std::string, SourceLocation>> written; // path -> block, where
    for (const Candidate& c : candidates) {
        if (!c.params) continue;
        const Parameters& params = c.params->params;
        const BlockSpec& spec = c.registered->spec;
        for (const auto& [ports, param] : {std::pair(&c.inputs, &spec.input_ports_param),
                                           std::pair(&c.outputs, &spec.output_ports_param)}) {
            // Output ports may come from two parameters (csv_source's columns and streams).
            std::string named_by = *param;
            if (ports == &c.outputs && !spec.output_groups_param.empty() &&
                params.has(spec.output_groups_param))
                named_by = named_by.empty() ? spec.output_groups_param
                                            : named_by + " and " + spec.output_groups_param;
            const std::string& where = param->empty() ? spec.output_groups_param : *param;
            std::map<std::string, std::size_t> seen;
            for (const PortSpec& p : *ports)
                if (++seen[p.name] == 2)
                    out.error(params.where(where),
                              "'" + c.entry->name + "': the port '" + p.name +
                                  "' is named twice in " + named_by,
                              "give every entry of " + named_by + " its own name");
        }
        for (const ParamSpec& p : spec.params) {
            if (p.type != ParamType::output_path || !params.has(p.name)) continue;
            const std::string path = params.string(p.name);
            const auto [it, fresh] =
                written.emplace(path, std::pair(c.entry->name, params.where(p.name)));
            if (!fresh)
                out.error(params.where(p.name),
                          "'" + c.entry->name + "' writes '" + path + "', as '" + it->second.first +
                              "' does (" + it->second.second.str() + "): one result would be lost",
                          "give each output its own path");
        }
    }
}

std::vector<std::string> port_names(const std::vector<PortSpec>& ports) {
    std::vector<std::string> names;
    for (const PortSpec& p : ports) names.push_back(p.name);
    return names;
}

std::optional<std::size_t> find_port(const std::vector<PortSpec>& ports, std::string_view name) {
    for (std::size_t i = 0; i < ports.size(); ++i)
        if (ports[i].name == name) return i;
    return std::nullopt;
}

// Resolves one side of a connection to a port index, reporting what is wrong.
std::optional<std::size_t> resolve_port(const PortRef& ref, const Candidate& block, bool output,
                                        Diagnostics& out) {
    const BlockSpec& spec = block.registered->spec;
    const auto& ports = output ? block.outputs : block.inputs;
    const auto& other = output ? block.inputs : block.outputs;
    const char* side = output ? "output" : "input";
    if (ref.port.empty()) {
        if (ports.size() == 1) return 0;
        if (ports.empty()) {
            out.error(ref.where,
                      "block '" + ref.block + "' (" + spec.type + ") has no " + side + "s",
                      output ? "a sink cannot feed other blocks" : "a source takes no input");
            return std::nullopt;
        }
        std::string list;
        for (const PortSpec& p : ports) list += (list.empty() ? "" : ", ") + p.name;
        out.error(ref.where, "block '" + ref.block + "' has several " + side + "s; name one",
                  "write '" + ref.block + "." + ports.front().name + "' (" + side + "s: " + list +
                      ")");
        return std::nullopt;
    }
    if (auto i = find_port(ports, ref.port)) return i;
    std::string hint = suggestion(ref.port, port_names(ports));
    if (find_port(other, ref.port))
        hint = "'" + ref.port + "' is an " + (output ? "input" : "output") + " of '" + ref.block +
               "'; connections go from an output to an input";
    out.error(ref.where,
              "block '" + ref.block + "' (" + spec.type + ") has no " + side + " '" + ref.port +
                  "'",
              hint);
    return std::nullopt;
}

std::string make_provenance(const GraphDocument& doc, const std::vector<Candidate>& candidates,
                            const std::vector<std::size_t>& order, const PlanOptions& options) {
    Json parameters = Json::object();
    for (std::size_t i : order) {
        const Candidate& c = candidates[i];
        Json block = {{"type", c.registered->spec.type}};
        for (const auto& [k, v] : c.params->params.all()) block[k] = v.to_toml();
        parameters[c.entry->name] = std::move(block);
    }
    const Json provenance = {{"sensorflow", sdk_version},
                             {"graph", doc.file.string()},
                             {"graph_hash", doc.content_hash},
                             {"overrides", options.overrides},
                             {"parameters", std::move(parameters)}};
    return provenance.dump(-1, ' ', false, Json::error_handler_t::replace);
}

std::string port_identifier(std::string name) {
    for (char& ch : name)
        if (!(std::isalnum(static_cast<unsigned char>(ch)) || ch == '_')) ch = '_';
    if (name.empty() || std::isdigit(static_cast<unsigned char>(name[0]))) name = "_" + name;
    return name;
}

bool same_rate(double a, double b) {
    return std::abs(a - b) <= 1e-9 * std::max(std::abs(a), std::abs(b));
}

std::string rate_text(double hz) {
    return detail::format_real(hz) + " Hz";
}

std::vector<PortSpec> named_ports(const BlockSpec& spec, const Parameters& params, bool outputs) {
    const std::string& param = outputs ? spec.output_ports_param : spec.input_ports_param;
    if (param.empty() || !params.has(param)) return outputs ? spec.outputs : spec.inputs;
    std::vector<PortSpec> ports;
    const Value& list = params.value(param);
    if (!list.is_array()) return ports;
    for (const Value& v : list.as_array()) {
        std::string name = v.is_integer()  ? "col" + std::to_string(v.as_integer())
                           : v.is_string() ? port_identifier(v.as_string())
                                           : std::string("?");
        ports.push_back(
            {std::move(name), spec.ports_param_doc, {}, false, spec.ports_param_channels});
    }
    return ports;
}

} // namespace

std::vector<PortSpec> effective_ports(const BlockSpec& spec, const Parameters& params,
                                      bool outputs) {
    std::vector<PortSpec> ports = named_ports(spec, params, outputs);
    if (outputs && !spec.output_groups_param.empty() && params.has(spec.output_groups_param)) {
        const Value& groups = params.value(spec.output_groups_param);
        if (groups.is_table())
            for (const auto& [key, _] : groups.as_table())
                ports.push_back({port_identifier(key),
                                 "the channels this group lists",
                                 {},
                                 false,
                                 any_channels});
    }
    return ports;
}

namespace {

// Where whole-record blocks and the executor spill: --scratch or TMPDIR, checked here so that a
// bad TMPDIR is one clear error before anything runs, not a library message in the middle.
fs::path scratch_folder(const PlanOptions& options, Diagnostics& out) {
    fs::path dir = options.scratch_dir;
    std::string origin = "the scratch folder";
    if (dir.empty()) {
        const char* tmpdir = std::getenv("TMPDIR");
        dir = tmpdir && *tmpdir ? fs::path(tmpdir) : fs::path("/tmp");
        origin = tmpdir && *tmpdir ? "TMPDIR" : "the temporary folder";
    }
    std::error_code ec;
    if (!fs::is_directory(dir, ec))
        out.error({}, origin + " '" + printable(dir.string()) + "' is not an existing folder",
                  "set TMPDIR to an existing, writable folder (or unset it for /tmp)");
    return dir;
}

std::size_t chosen_chunk_size(const GraphDocument& document, const PlanOptions& options,
                              Diagnostics& out) {
    // Chunk size: the command line wins over the file.
    if (options.chunk_size) {
        if (*options.chunk_size < 1 || *options.chunk_size > max_chunk_size)
            out.error({"--chunk-size", 0, 0},
                      "chunk size must be between 1 and " + std::to_string(max_chunk_size));
        else
            return *options.chunk_size;
    } else if (document.chunk_size) {
        const Value& v = *document.chunk_size;
        if (!v.is_integer() || v.as_integer() < 1 ||
            v.as_integer() > static_cast<std::int64_t>(max_chunk_size))
            out.error(v.where(),
                      "graph.chunk_size must be an integer from 1 to " +
                          std::to_string(max_chunk_size) + ", not " + v.to_toml(),
                      "a few thousand samples is a good default (4096)");
        else
            return static_cast<std::size_t>(v.as_integer());
    }

    return default_chunk_size;
}

std::vector<Candidate> resolve_blocks(const GraphDocument& document, const PluginRegistry& registry,
                                      const PlanOptions& options,
                                      std::map<std::string, std::size_t>& index_of,
                                      Diagnostics& out) {
    // Block types and parameters.
    const PathBases bases{document.file.parent_path(), options.output_dir,
                          options.outputs_anywhere};
    std::vector<Candidate> candidates;
    const std::vector<std::string> types = registry.block_types();
    for (const BlockEntry& entry : document.blocks) {
        index_of[entry.name] = candidates.size();
        Candidate c{&entry, registry.find(entry.type), std::nullopt, {}, {}};
        if (!c.registered) {
            if (entry.type.empty())
                out.error(entry.type_where, "block '" + entry.name + "' has an empty type",
                          "write its type, e.g. type = \"gain\" (`sensorflow blocks` lists them)");
            else {
                std::string hint = suggestion(entry.type, types);
                if (nearest_name(entry.type, types).empty())
                    hint += (hint.empty() ? "" : " ") + std::string("(see `sensorflow blocks`)");
                out.error(entry.type_where, "unknown block type '" + entry.type + "'", hint);
            }
        } else {
            c.params = check_parameters(entry, c.registered->spec, bases, out);
            if (c.params) {
                c.inputs = effective_ports(c.registered->spec, c.params->params, false);
                c.outputs = effective_ports(c.registered->spec, c.params->params, true);
            }
        }
        candidates.push_back(std::move(c));
    }

    return candidates;
}

// Connections between the blocks' ports (the graph file's, one per channel group), with every
// input fed once.
std::vector<PlannedEdge>
resolve_connections(const GraphDocument& document, const std::vector<Candidate>& candidates,
                    const std::map<std::string, std::size_t>& index_of,
                    std::map<std::pair<std::size_t, std::size_t>, SourceLocation>& fed,
                    Diagnostics& out) {
    // Connections.
    std::vector<std::string> block_names;
    for (const BlockEntry& b : document.blocks) block_names.push_back(b.name);
    std::vector<PlannedEdge> edges;
    for (const Connection& c : document.connections) {
        std::optional<std::size_t> from, to;
        for (const PortRef* ref : {&c.from, &c.to}) {
            auto it = index_of.find(ref->block);
            if (it == index_of.end())
                out.error(ref->where, "no block named '" + ref->block + "'",
                          suggestion(ref->block, block_names));
            else
                (ref == &c.from ? from : to) = it->second;
        }
        // Resolve each side that can be resolved, so that one bad block does not make its
        // neighbours' inputs look unconnected.
        std::optional<std::size_t> from_port, to_port;
        if (from && candidates[*from].params)
            from_port = resolve_port(c.from, candidates[*from], true, out);
        if (to && candidates[*to].params) to_port = resolve_port(c.to, candidates[*to], false, out);
        if (!to_port) continue;
        auto [it, inserted] = fed.emplace(std::make_pair(*to, *to_port), c.to.where);
        if (!inserted) {
            const std::string port = candidates[*to].inputs[*to_port].name;
            out.error(c.to.where, "input '" + c.to.block + "." + port + "' is fed twice",
                      "it is already fed at " + it->second.str() +
                          "; to combine two streams use an 'add' block");
            continue;
        }
        if (!from_port) continue;
        edges.push_back({*from, *from_port, *to, *to_port, c.to.where});
    }

    return edges;
}

void check_inputs_connected(
    const GraphDocument& document, const std::vector<Candidate>& candidates,
    const std::map<std::pair<std::size_t, std::size_t>, SourceLocation>& fed, Diagnostics& out) {
    // Unconnected inputs, and a graph that writes nothing.
    bool has_sink = false;
    for (std::size_t b = 0; b < candidates.size(); ++b) {
        const Candidate& c = candidates[b];
        if (!c.registered || !c.params) continue;
        has_sink = has_sink || c.registered->spec.kind() == BlockKind::sink;
        const auto& inputs = c.inputs;
        for (std::size_t i = 0; i < inputs.size(); ++i)
            if (!inputs[i].optional && !fed.count({b, i}))
                out.error(c.entry->where,
                          "input '" + c.entry->name + "." + inputs[i].name + "' is not connected",
                          "add \"SOURCE.out -> " + c.entry->name + "." + inputs[i].name +
                              "\" to graph.connections");
    }
    if (!has_sink && !candidates.empty() && out.empty())
        out.error(document.graph_where.known() ? document.graph_where
                                               : SourceLocation{document.file.string(), 1, 1},
                  "the graph has no sink, so it would compute nothing that is kept",
                  "add a sink such as [blocks.out] type = \"csv_sink\" or type = \"stats\"");
}

// Cycles (Boost.Graph strong components: every component with more than one block, or a block
// feeding itself, is a cycle); returns the graph for ordering.
Digraph check_cycles(const std::vector<Candidate>& candidates,
                     const std::vector<PlannedEdge>& edges, Diagnostics& out) {
    Digraph graph(candidates.size());
    for (const PlannedEdge& e : edges) boost::add_edge(e.from_block, e.to_block, graph);
    {
        std::vector<int> component(candidates.size());
        const int count = boost::strong_components(
            graph, boost::make_iterator_property_map(component.begin(),
                                                     boost::get(boost::vertex_index, graph)));
        std::vector<std::vector<std::size_t>> members(static_cast<std::size_t>(count));
        for (std::size_t v = 0; v < candidates.size(); ++v)
            members[static_cast<std::size_t>(component[v])].push_back(v);
        for (const auto& group : members) {
            bool cyclic = group.size() > 1;
            const PlannedEdge* closing = nullptr;
            for (const PlannedEdge& e : edges)
                if (component[e.from_block] == component[group.front()] &&
                    component[e.to_block] == component[group.front()]) {
                    cyclic = cyclic || e.from_block == e.to_block;
                    if (!closing) closing = &e;
                }
            if (!cyclic || !closing) continue;
            // Name the blocks in the order the cycle visits them: shortest path back to the start.
            const std::size_t start = closing->to_block;
            std::map<std::size_t, std::size_t> parent;
            std::deque<std::size_t> queue{start};
            bool closed = false;
            std::size_t last = start;
            while (!queue.empty() && !closed) {
                const std::size_t v = queue.front();
                queue.pop_front();
                for (const PlannedEdge& e : edges) {
                    if (e.from_block != v || component[e.to_block] != component[start]) continue;
                    if (e.to_block == start) {
                        last = v;
                        closed = true;
                        break;
                    }
                    if (!parent.count(e.to_block)) {
                        parent[e.to_block] = v;
                        queue.push_back(e.to_block);
                    }
                }
            }
            std::vector<std::string> path{candidates[start].entry->name};
            std::vector<std::string> back;
            for (std::size_t v = last; v != start; v = parent[v])
                back.push_back(candidates[v].entry->name);
            path.insert(path.end(), back.rbegin(), back.rend());
            std::string text;
            for (const std::string& n : path) text += n + " -> ";
            text += path.front();
            out.error(closing->where, "the graph has a cycle: " + text,
                      "sensorflow graphs are acyclic: remove one of these connections");
        }
    }
    return graph;
}

std::string channel_count_text(std::size_t channels) {
    if (channels == any_channels) return "any number of channels";
    return channels == 1 ? "one channel" : std::to_string(channels) + " channels";
}

// Short names for a stream's channels, for port and instance names: the channels' own names
// when they have distinct ones, else their numbers.
std::vector<std::string> channel_labels(const std::vector<StreamInfo>& channels) {
    std::vector<std::string> labels;
    bool named = true;
    for (const StreamInfo& s : channels) {
        named = named && !s.channel.empty() &&
                std::find(labels.begin(), labels.end(), s.channel) == labels.end();
        labels.push_back(s.channel);
    }
    if (!named)
        for (std::size_t i = 0; i < labels.size(); ++i) labels[i] = std::to_string(i);
    return labels;
}

std::string replace_all(std::string text, std::string_view what, const std::string& with) {
    for (std::size_t at = text.find(what); at != std::string::npos;
         at = text.find(what, at + with.size()))
        text.replace(at, what.size(), with);
    return text;
}

bool is_path(const ParamSpec* p) {
    return p && (p->type == ParamType::input_path || p->type == ParamType::output_path);
}

// Starts the graph's blocks in topological order and lays them out as the executor runs them:
// one instance per channel for blocks applied per channel, one port per channel for the others.
class BlockStarter {
public:
    BlockStarter(Plan& plan, std::vector<Candidate>& candidates,
                 const std::vector<PlannedEdge>& edges, const PlanOptions& options,
                 Diagnostics& out)
        : plan_(plan)
        , candidates_(candidates)
        , edges_(edges)
        , options_(options)
        , out_(out)
        , started_(candidates.size()) {}

    // A block whose upstream failed is not started (its inputs are unknown), but independent
    // branches still report their own errors.
    void start(std::size_t c) {
        const Candidate& block = candidates_[c];
        std::vector<const PlannedEdge*> feed(block.inputs.size(), nullptr);
        for (const PlannedEdge& e : edges_)
            if (e.to_block == c) feed[e.to_port] = &e;
        std::vector<std::size_t> channels(block.inputs.size(), 0); // 0: not connected
        for (std::size_t p = 0; p < feed.size(); ++p) {
            if (!feed[p]) continue;
            const Started& from = started_[feed[p]->from_block];
            if (!from.usable) return;
            channels[p] = from.streams[feed[p]->from_port].size();
        }
        const std::optional<std::size_t> instances = instance_count(block, feed, channels);
        if (!instances) return;
        std::vector<std::string> labels;
        if (*instances > 1)
            for (std::size_t p = 0; p < feed.size() && labels.empty(); ++p)
                if (channels[p] == *instances)
                    labels = channel_labels(upstream(feed[p]).streams[feed[p]->from_port]);

        Started& result = started_[c];
        result.streams.assign(block.outputs.size(), {});
        result.channels.assign(block.outputs.size(), {});
        for (std::size_t lane = 0; lane < *instances; ++lane)
            if (!start_instance(block, feed, channels, labels, lane, result)) return;
        result.usable = true;
    }

private:
    struct ChannelRef {
        std::size_t block, port; // in the plan
    };
    struct Started {
        bool usable = false;
        std::vector<std::vector<StreamInfo>> streams; // per output port, per channel
        std::vector<std::vector<ChannelRef>> channels;
    };

    const Started& upstream(const PlannedEdge* e) const { return started_[e->from_block]; }

    std::string stream_name(const ChannelRef& ref) const {
        const PlannedBlock& b = plan_.blocks[ref.block];
        return b.name + "." + b.output_ports[ref.port].name;
    }

    // How many instances the block runs as: one per channel of its multichannel inputs when it
    // is applied per channel, else one; nothing when the inputs do not fit its ports.
    std::optional<std::size_t> instance_count(const Candidate& block,
                                              const std::vector<const PlannedEdge*>& feed,
                                              const std::vector<std::size_t>& channels) {
        const BlockSpec& spec = block.registered->spec;
        const std::string& name = block.entry->name;
        bool ok = true;
        std::size_t instances = 1;
        for (std::size_t p = 0; p < feed.size(); ++p) {
            if (!feed[p]) continue;
            const std::size_t want = block.inputs[p].channels, have = channels[p];
            if (spec.per_channel()) {
                if (have == 1 || have == instances) continue;
                if (instances == 1) {
                    instances = have;
                    continue;
                }
                out_.error(feed[p]->where,
                           "'" + name + "' (" + spec.type +
                               ") is applied per channel, but its inputs carry " +
                               std::to_string(instances) + " and " + std::to_string(have) +
                               " channels",
                           "give its multichannel inputs one channel count ('pick' the channels "
                           "you need), or feed it one channel");
                ok = false;
            } else if (want != any_channels && want != have) {
                out_.error(feed[p]->where,
                           "'" + name + "." + block.inputs[p].name + "' takes " +
                               channel_count_text(want) + ", but '" +
                               without_channel(
                                   stream_name(upstream(feed[p]).channels[feed[p]->from_port][0])) +
                               "' is a stream of " + channel_count_text(have),
                           want == 1 ? "pick one channel with a 'pick' block"
                                     : "group " + channel_count_text(want) +
                                           " into one stream (csv_source's streams, or a "
                                           "'merge' block)");
                ok = false;
            }
        }
        if (!ok) return std::nullopt;
        bool placeholder = false; // {channel} is for blocks applied per channel only
        for (const auto& [key, value] : block.params->params.all())
            if (instances == 1 && is_path(spec.find_param(key)) && value.is_string() &&
                value.as_string().find(channel_placeholder) != std::string::npos) {
                out_.error(value.where(),
                           "'" + name + "." + key + "' names {channel}, but '" + name +
                               "' is not applied per channel (its inputs carry one channel)",
                           "write the file's own name, or feed the block a multichannel stream");
                placeholder = true;
            }
        if (placeholder) return std::nullopt;
        return instances;
    }

    // One instance's parameters: its channel put into file paths (an output file without
    // {channel} gets ".CHANNEL" before its extension, so the instances never share a file).
    std::optional<Parameters> instance_parameters(const Candidate& block,
                                                  const std::string& channel) {
        const BlockSpec& spec = block.registered->spec;
        Value::Table values = block.params->params.all();
        bool ok = true;
        for (auto& [key, value] : values) {
            const ParamSpec* p = spec.find_param(key);
            if (!is_path(p) || !value.is_string()) continue;
            std::string path = value.as_string();
            if (path.find(channel_placeholder) != std::string::npos) {
                path = replace_all(path, channel_placeholder, channel);
            } else if (p->type == ParamType::output_path) {
                const fs::path file(path);
                path = (file.parent_path() /
                        (file.stem().string() + "." + channel + file.extension().string()))
                           .string();
            }
            std::error_code ec;
            if (p->type == ParamType::input_path && !fs::is_regular_file(path, ec)) {
                out_.error(value.where(),
                           "input file '" + path + "' (channel " + channel + " of '" +
                               block.entry->name + "') not found",
                           "{channel} in the path stands for each channel's name in turn");
                ok = false;
            }
            value = Value(path, value.where());
        }
        if (!ok) return std::nullopt;
        return Parameters(std::move(values), block.params->params.block_location());
    }

    // Units, timing and rates of one instance's inputs against its ports.
    bool check_inputs(const Candidate& block, const std::vector<const PlannedEdge*>& feed,
                      const std::vector<std::vector<StreamInfo>>& inputs,
                      const std::vector<std::vector<ChannelRef>>& sources) {
        const BlockSpec& spec = block.registered->spec;
        const std::string& name = block.entry->name;
        bool ok = true;
        const StreamInfo* first = nullptr;
        for (std::size_t p = 0; p < feed.size(); ++p) {
            if (!feed[p]) continue;
            const PlannedEdge& e = *feed[p];
            const std::string& want = block.inputs[p].unit;
            for (std::size_t k = 0; k < inputs[p].size(); ++k) {
                const StreamInfo& s = inputs[p][k];
                if (want.empty() || s.unit.empty() || want == s.unit) continue;
                out_.error(e.where,
                           "unit mismatch: '" + stream_name(sources[p][k]) + "' carries " + s.unit +
                               " but '" + name + "." + block.inputs[p].name + "' expects " + want,
                           "insert a unit_convert block, or correct the source's unit");
                ok = false;
                break;
            }
            const StreamInfo& s = inputs[p].front();
            if (spec.needs_uniform_rate && !s.is_uniform()) {
                out_.error(e.where,
                           "'" + name + "' (" + spec.type +
                               ") needs uniformly sampled input, but this stream has irregular "
                               "timestamps",
                           "put a 'resample' block before it to bring the stream onto a "
                           "uniform grid");
                ok = false;
            }
            if (!first) {
                first = &s;
            } else if (spec.alignment == Alignment::aligned) {
                if (!same_rate(first->sample_rate_hz, s.sample_rate_hz)) {
                    out_.error(e.where,
                               "sample-rate mismatch at '" + name +
                                   "': " + rate_text(first->sample_rate_hz) + " on one input, " +
                                   rate_text(s.sample_rate_hz) + " on '" + block.inputs[p].name +
                                   "'",
                               "the inputs of '" + spec.type +
                                   "' must share one rate: resample or decimate one of them, or "
                                   "use 'align'");
                    ok = false;
                } else if (first->timing != s.timing) {
                    out_.error(e.where, "'" + name + "' mixes a uniform and an irregular input",
                               "resample the irregular one onto a uniform grid first");
                    ok = false;
                }
            }
        }
        return ok;
    }

    // The outputs a block starts with: copies of its first connected input, with as many
    // channels as the port declares (any_channels: those of its first input of any count).
    static std::vector<std::vector<StreamInfo>>
    initial_outputs(const Candidate& block, const std::vector<std::vector<StreamInfo>>& inputs,
                    const std::vector<std::size_t>& channels) {
        const StreamInfo* first = nullptr;
        const std::vector<StreamInfo>* any_input = nullptr;
        for (std::size_t p = 0; p < inputs.size(); ++p) {
            if (channels[p] == 0) continue;
            if (!first) first = &inputs[p].front();
            if (!any_input && block.inputs[p].channels == any_channels) any_input = &inputs[p];
        }
        std::vector<std::vector<StreamInfo>> outputs;
        for (const PortSpec& port : block.outputs) {
            const std::size_t count = port.channels == any_channels && any_input
                                          ? any_input->size()
                                          : std::max<std::size_t>(port.channels, 1);
            // Channels named like those of an input of the same count (x, y, z in, x, y, z out).
            const std::vector<StreamInfo>* like = nullptr;
            for (std::size_t p = 0; p < inputs.size() && !like; ++p)
                if (channels[p] == count) like = &inputs[p];
            if (like) {
                outputs.push_back(*like);
            } else {
                StreamInfo base = first ? *first : StreamInfo{};
                base.channel.clear();
                outputs.emplace_back(count, base);
            }
        }
        return outputs;
    }

    // Rates, lengths and names of a started block's outputs; false on an invalid one.
    bool settle_outputs(const Candidate& block, const StreamInfo* first, RateChange rate,
                        std::vector<std::vector<StreamInfo>>& outputs) {
        const BlockSpec& spec = block.registered->spec;
        const std::string& name = block.entry->name;
        if (rate.interpolation == 0 || rate.decimation == 0 ||
            (!spec.changes_rate && (rate.interpolation != 1 || rate.decimation != 1))) {
            out_.error(block.entry->where,
                       "'" + name + "' declared an invalid rate change (plugin error)");
            return false;
        }
        bool ok = true;
        for (std::size_t p = 0; p < outputs.size(); ++p) {
            const std::size_t declared = block.outputs[p].channels;
            if ((declared != any_channels && outputs[p].size() != declared) ||
                (spec.per_channel() && outputs[p].size() != 1)) {
                out_.error(block.entry->where,
                           "'" + name + "' output '" + block.outputs[p].name + "' has " +
                               std::to_string(outputs[p].size()) + " channels, not the " +
                               channel_count_text(declared) + " its port declares (plugin error)");
                ok = false;
            }
            for (StreamInfo& s : outputs[p]) {
                if (first && spec.changes_rate &&
                    same_rate(s.sample_rate_hz, first->sample_rate_hz))
                    s.sample_rate_hz = first->sample_rate_hz * rate.interpolation / rate.decimation;
                // A fixed-ratio block makes ceil(n U / D) samples of n (spec.hpp, Production).
                if (first && first->length && s.length == first->length &&
                    spec.production == Production::fixed_ratio &&
                    (rate.interpolation != 1 || rate.decimation != 1))
                    s.length = (*first->length * rate.interpolation + rate.decimation - 1) /
                               rate.decimation;
                if (!(s.sample_rate_hz > 0) || !std::isfinite(s.sample_rate_hz)) {
                    out_.error(
                        block.entry->where,
                        "'" + name + "' output '" + block.outputs[p].name +
                            "' has no valid sample rate (" + rate_text(s.sample_rate_hz) + ")",
                        spec.kind() == BlockKind::source ? "set the source's sample rate parameter"
                                                         : "");
                    ok = false;
                    break;
                }
                if (!s.is_uniform() && rate.interpolation != 1) {
                    out_.error(block.entry->where,
                               "'" + name + "' cannot interpolate an irregular stream",
                               "resample the stream onto a uniform grid first");
                    ok = false;
                    break;
                }
                if (s.name.empty()) s.name = name + "." + block.outputs[p].name;
            }
        }
        return ok;
    }

    // Ports as the executor sees them: one per channel, "gyro[x]" for a multichannel port.
    static std::vector<PortSpec> channel_ports(const std::vector<PortSpec>& ports,
                                               const std::vector<std::vector<StreamInfo>>& streams,
                                               std::vector<std::size_t>& first) {
        std::vector<PortSpec> out;
        first.clear();
        for (std::size_t p = 0; p < ports.size(); ++p) {
            first.push_back(out.size());
            const std::vector<std::string> labels = channel_labels(streams[p]);
            for (std::size_t k = 0; k < streams[p].size(); ++k) {
                PortSpec port = ports[p];
                if (streams[p].size() > 1) port.name += "[" + labels[k] + "]";
                port.channels = 1;
                out.push_back(std::move(port));
            }
        }
        first.push_back(out.size());
        return out;
    }

    // Instance `lane` of a block applied per channel (labels: its instances' channels), or the
    // block's only instance (labels empty).
    bool start_instance(const Candidate& block, const std::vector<const PlannedEdge*>& feed,
                        const std::vector<std::size_t>& channels,
                        const std::vector<std::string>& labels, std::size_t lane, Started& result) {
        const std::string* lane_channel = labels.empty() ? nullptr : &labels[lane];
        const BlockSpec& spec = block.registered->spec;
        std::optional<Parameters> params =
            lane_channel ? instance_parameters(block, *lane_channel) : block.params->params;
        if (!params) return false;

        // The instance's inputs: all channels, or for one instance of several its own channel
        // (a single-channel input is shared by all).
        std::vector<std::vector<StreamInfo>> inputs(feed.size(), {StreamInfo{}});
        std::vector<std::vector<ChannelRef>> sources(feed.size());
        std::vector<bool> connected(feed.size(), false);
        std::vector<std::size_t> instance_channels(feed.size(), 0);
        const StreamInfo* first = nullptr;
        for (std::size_t p = 0; p < feed.size(); ++p) {
            if (!feed[p]) continue;
            const Started& from = upstream(feed[p]);
            const auto& streams = from.streams[feed[p]->from_port];
            const auto& refs = from.channels[feed[p]->from_port];
            if (lane_channel) {
                const std::size_t k = channels[p] == 1 ? 0 : lane;
                inputs[p] = {streams[k]};
                sources[p] = {refs[k]};
            } else {
                inputs[p] = streams;
                sources[p] = refs;
            }
            connected[p] = true;
            instance_channels[p] = inputs[p].size();
            if (!first) first = &inputs[p].front();
        }
        if (!check_inputs(block, feed, inputs, sources)) return false;

        const std::string name =
            lane_channel ? block.entry->name + "[" + *lane_channel + "]" : block.entry->name;
        StartContext ctx;
        ContextAccess::setup(ctx, {&*params, name, inputs, connected,
                                   initial_outputs(block, inputs, instance_channels),
                                   plan_.chunk_size, options_.dry_run, plan_.live,
                                   options_.stop_check, plan_.scratch_dir, plan_.provenance});
        auto report = [&](const ConfigError& e) {
            out_.error(e.where().known() ? e.where() : block.entry->where,
                       "'" + block.entry->name + "': " + e.what(), e.hint());
        };
        std::unique_ptr<Block> instance;
        try {
            instance = block.registered->create();
            instance->start(ctx);
        } catch (const ConfigError& e) {
            for (const ConfigError& p : ContextAccess::problems(ctx)) report(p);
            report(e);
            return false;
        } catch (const std::exception& e) {
            out_.error(block.entry->where,
                       "'" + name + "' (" + spec.type + ") failed to start: " + e.what());
            return false;
        }
        if (!ContextAccess::problems(ctx).empty()) {
            for (const ConfigError& p : ContextAccess::problems(ctx)) report(p);
            return false;
        }
        const RateChange rate = ContextAccess::rate_change(ctx);
        std::vector<std::vector<StreamInfo>> outputs = std::move(ContextAccess::outputs(ctx));
        if (!settle_outputs(block, first, rate, outputs)) return false;
        if (lane_channel)
            for (auto& port : outputs) port.front().channel = *lane_channel;

        const std::size_t index = plan_.blocks.size();
        PlannedBlock& b = plan_.blocks.emplace_back();
        b.name = name;
        b.lane = lane;
        b.lanes = std::max<std::size_t>(labels.size(), 1);
        b.registered = block.registered;
        b.where = block.entry->where;
        b.params = std::move(*params);
        b.defaulted = block.params->defaulted;
        b.missing_policy = chosen_missing_policy(spec, b.params);
        b.input_ports = channel_ports(block.inputs, inputs, b.input_first);
        b.output_ports = channel_ports(block.outputs, outputs, b.output_first);
        b.input_edges.assign(b.input_ports.size(), std::nullopt);
        b.output_edges.assign(b.output_ports.size(), {});
        for (const auto& port : inputs) b.inputs.insert(b.inputs.end(), port.begin(), port.end());
        for (const auto& port : outputs)
            b.outputs.insert(b.outputs.end(), port.begin(), port.end());
        b.rate = rate;
        b.block = std::move(instance);

        for (std::size_t p = 0; p < feed.size(); ++p)
            for (std::size_t k = 0; k < sources[p].size(); ++k) {
                const ChannelRef& from = sources[p][k];
                const std::size_t port = b.input_first[p] + k;
                b.input_edges[port] = plan_.edges.size();
                plan_.blocks[from.block].output_edges[from.port].push_back(plan_.edges.size());
                plan_.edges.push_back({from.block, from.port, index, port, feed[p]->where});
            }
        for (std::size_t p = 0; p < outputs.size(); ++p)
            for (std::size_t k = 0; k < outputs[p].size(); ++k) {
                result.streams[p].push_back(outputs[p][k]);
                result.channels[p].push_back({index, b.output_first[p] + k});
            }
        return true;
    }

    Plan& plan_;
    std::vector<Candidate>& candidates_;
    const std::vector<PlannedEdge>& edges_;
    const PlanOptions& options_;
    Diagnostics& out_;
    std::vector<Started> started_;
};

} // namespace

Plan build_plan(GraphDocument document, const PluginRegistry& registry,
                const PlanOptions& options) {
    Diagnostics out;
    registry.report_conflicts(out);

    Plan plan;
    plan.chunk_size = chosen_chunk_size(document, options, out);
    std::map<std::string, std::size_t> index_of;
    std::vector<Candidate> candidates = resolve_blocks(document, registry, options, index_of, out);
    check_unique_names(candidates, out);
    std::map<std::pair<std::size_t, std::size_t>, SourceLocation> fed; // (block, input) -> where
    const std::vector<PlannedEdge> edges =
        resolve_connections(document, candidates, index_of, fed, out);
    check_inputs_connected(document, candidates, fed, out);
    const Digraph graph = check_cycles(candidates, edges, out);
    if (!out.empty()) throw GraphError(std::move(out));

    // Topological order (Boost.Graph returns it reversed).
    std::vector<std::size_t> reversed;
    boost::topological_sort(graph, std::back_inserter(reversed));
    const std::vector<std::size_t> order(reversed.rbegin(), reversed.rend());

    plan.provenance = make_provenance(document, candidates, order, options);
    plan.strict_missing = options.strict_missing || document.strict_missing;
    plan.fuse = options.fuse;
    plan.scratch_dir = scratch_folder(options, out);
    plan.live = std::any_of(candidates.begin(), candidates.end(),
                            [](const Candidate& c) { return c.registered->spec.live; });
    BlockStarter starter{plan, candidates, edges, options, out};
    for (std::size_t c : order) starter.start(c);
    if (!out.empty()) throw GraphError(std::move(out));
    plan.document = std::move(document);
    return plan;
}

} // namespace sensorflow::runtime
