#include "runtime/plan.hpp"

#include "runtime/context_access.hpp"
#include "runtime/missing_data.hpp"
#include "runtime/nearest_name.hpp"
#include "runtime/parameter_check.hpp"

#include <sensorflow/json.hpp>
#include <sensorflow/version.hpp>

#include <boost/graph/adjacency_list.hpp>
#include <boost/graph/strong_components.hpp>
#include <boost/graph/topological_sort.hpp>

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
            std::map<std::string, std::size_t> seen;
            for (const PortSpec& p : *ports)
                if (++seen[p.name] == 2)
                    out.error(params.where(*param),
                              "'" + c.entry->name + "': the port '" + p.name +
                                  "' is named twice in " + *param,
                              "give every entry of " + *param + " its own name");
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

std::string make_provenance(const GraphDocument& doc, const std::vector<PlannedBlock>& blocks,
                            const PlanOptions& options) {
    Json parameters = Json::object();
    for (const PlannedBlock& b : blocks) {
        Json block = {{"type", b.spec().type}};
        for (const auto& [k, v] : b.params.all()) block[k] = v.to_toml();
        parameters[b.name] = std::move(block);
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

} // namespace

std::vector<PortSpec> effective_ports(const BlockSpec& spec, const Parameters& params,
                                      bool outputs) {
    const std::string& param = outputs ? spec.output_ports_param : spec.input_ports_param;
    if (param.empty() || !params.has(param)) return outputs ? spec.outputs : spec.inputs;
    std::vector<PortSpec> ports;
    const Value& list = params.value(param);
    if (!list.is_array()) return ports;
    for (const Value& v : list.as_array()) {
        std::string name = v.is_integer()  ? "col" + std::to_string(v.as_integer())
                           : v.is_string() ? port_identifier(v.as_string())
                                           : std::string("?");
        ports.push_back({std::move(name), spec.ports_param_doc, {}, false});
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

} // namespace

Plan build_plan(GraphDocument document, const PluginRegistry& registry,
                const PlanOptions& options) {
    Diagnostics out;
    registry.report_conflicts(out);

    Plan plan;
    // Chunk size: the command line wins over the file.
    if (options.chunk_size) {
        if (*options.chunk_size < 1 || *options.chunk_size > max_chunk_size)
            out.error({"--chunk-size", 0, 0},
                      "chunk size must be between 1 and " + std::to_string(max_chunk_size));
        else
            plan.chunk_size = *options.chunk_size;
    } else if (document.chunk_size) {
        const Value& v = *document.chunk_size;
        if (!v.is_integer() || v.as_integer() < 1 ||
            v.as_integer() > static_cast<std::int64_t>(max_chunk_size))
            out.error(v.where(),
                      "graph.chunk_size must be an integer from 1 to " +
                          std::to_string(max_chunk_size) + ", not " + v.to_toml(),
                      "a few thousand samples is a good default (4096)");
        else
            plan.chunk_size = static_cast<std::size_t>(v.as_integer());
    }

    // Block types and parameters.
    const PathBases bases{document.file.parent_path(), options.output_dir,
                          options.outputs_anywhere};
    std::vector<Candidate> candidates;
    std::map<std::string, std::size_t> index_of;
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

    check_unique_names(candidates, out);

    // Connections.
    std::vector<std::string> block_names;
    for (const BlockEntry& b : document.blocks) block_names.push_back(b.name);
    std::vector<PlannedEdge> edges;
    std::map<std::pair<std::size_t, std::size_t>, SourceLocation> fed; // (block, input) -> where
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

    // Cycles (Boost.Graph strong components: every component with more than one block, or a
    // block feeding itself, is a cycle).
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
    if (!out.empty()) throw GraphError(std::move(out));

    // Topological order (Boost.Graph returns it reversed).
    std::vector<std::size_t> reversed;
    boost::topological_sort(graph, std::back_inserter(reversed));
    std::vector<std::size_t> order(reversed.rbegin(), reversed.rend());
    std::vector<std::size_t> position(candidates.size());
    for (std::size_t i = 0; i < order.size(); ++i) position[order[i]] = i;

    plan.blocks.resize(order.size());
    for (std::size_t i = 0; i < order.size(); ++i) {
        Candidate& c = candidates[order[i]];
        PlannedBlock& b = plan.blocks[i];
        b.name = c.entry->name;
        b.registered = c.registered;
        b.where = c.entry->where;
        b.params = std::move(c.params->params);
        b.defaulted = std::move(c.params->defaulted);
        b.missing_policy = chosen_missing_policy(b.spec(), b.params);
        b.input_ports = std::move(c.inputs);
        b.output_ports = std::move(c.outputs);
        b.input_edges.assign(b.input_ports.size(), std::nullopt);
        b.output_edges.assign(b.output_ports.size(), {});
        b.inputs.assign(b.input_ports.size(), StreamInfo{});
    }
    for (PlannedEdge e : edges) {
        e.from_block = position[e.from_block];
        e.to_block = position[e.to_block];
        plan.blocks[e.to_block].input_edges[e.to_port] = plan.edges.size();
        plan.blocks[e.from_block].output_edges[e.from_port].push_back(plan.edges.size());
        plan.edges.push_back(e);
    }
    plan.provenance = make_provenance(document, plan.blocks, options);
    plan.strict_missing = options.strict_missing || document.strict_missing;

    // Start every block in order; a block whose upstream failed is not started (its inputs are
    // unknown), but independent branches still report their own errors.
    std::vector<bool> usable(plan.blocks.size(), false);
    const fs::path scratch = scratch_folder(options, out);
    plan.scratch_dir = scratch;
    for (std::size_t i = 0; i < plan.blocks.size(); ++i) {
        PlannedBlock& b = plan.blocks[i];
        const BlockSpec& spec = b.spec();
        bool inputs_ok = true;
        std::vector<bool> connected(b.input_ports.size(), false);
        const StreamInfo* first_input = nullptr;
        for (std::size_t p = 0; p < b.input_ports.size(); ++p) {
            if (!b.input_edges[p]) continue;
            const PlannedEdge& e = plan.edges[*b.input_edges[p]];
            if (!usable[e.from_block]) {
                inputs_ok = false;
                continue;
            }
            connected[p] = true;
            b.inputs[p] = plan.blocks[e.from_block].outputs[e.from_port];
            const StreamInfo& s = b.inputs[p];
            const std::string& want = b.input_ports[p].unit;
            if (!want.empty() && !s.unit.empty() && want != s.unit) {
                out.error(e.where,
                          "unit mismatch: '" + plan.blocks[e.from_block].name + "." +
                              plan.blocks[e.from_block].output_ports[e.from_port].name +
                              "' carries " + s.unit + " but '" + b.name + "." +
                              b.input_ports[p].name + "' expects " + want,
                          "insert a unit_convert block, or correct the source's unit");
                inputs_ok = false;
            }
            if (spec.needs_uniform_rate && !s.is_uniform()) {
                out.error(
                    e.where,
                    "'" + b.name + "' (" + spec.type +
                        ") needs uniformly sampled input, but this stream has irregular timestamps",
                    "put a 'resample' block before it to bring the stream onto a uniform grid");
                inputs_ok = false;
            }
            if (!first_input) {
                first_input = &b.inputs[p];
            } else if (spec.alignment == Alignment::aligned) {
                if (!same_rate(first_input->sample_rate_hz, s.sample_rate_hz)) {
                    out.error(e.where,
                              "sample-rate mismatch at '" + b.name +
                                  "': " + rate_text(first_input->sample_rate_hz) +
                                  " on one input, " + rate_text(s.sample_rate_hz) + " on '" +
                                  b.input_ports[p].name + "'",
                              "the inputs of '" + spec.type +
                                  "' must share one rate: resample or decimate one of them, or use "
                                  "'align'");
                    inputs_ok = false;
                } else if (first_input->timing != s.timing) {
                    out.error(e.where, "'" + b.name + "' mixes a uniform and an irregular input",
                              "resample the irregular one onto a uniform grid first");
                    inputs_ok = false;
                }
            }
        }
        if (!inputs_ok) continue;

        std::unique_ptr<Block> instance;
        StartContext ctx;
        std::vector<StreamInfo> outputs(b.output_ports.size(),
                                        first_input ? *first_input : StreamInfo{});
        ContextAccess::setup(ctx, {&b.params, b.name, b.inputs, connected, outputs, plan.chunk_size,
                                   options.dry_run, scratch, plan.provenance});
        auto report = [&](const ConfigError& e) {
            out.error(e.where().known() ? e.where() : b.where, "'" + b.name + "': " + e.what(),
                      e.hint());
        };
        try {
            instance = b.registered->registration.create();
            instance->start(ctx);
        } catch (const ConfigError& e) {
            for (const ConfigError& p : ContextAccess::problems(ctx)) report(p);
            report(e);
            continue;
        } catch (const std::exception& e) {
            out.error(b.where, "'" + b.name + "' (" + spec.type + ") failed to start: " + e.what());
            continue;
        }
        if (!ContextAccess::problems(ctx).empty()) {
            for (const ConfigError& p : ContextAccess::problems(ctx)) report(p);
            continue;
        }
        b.rate = ContextAccess::rate_change(ctx);
        b.outputs = ContextAccess::outputs(ctx);
        if (b.rate.interpolation == 0 || b.rate.decimation == 0 ||
            (!spec.changes_rate && (b.rate.interpolation != 1 || b.rate.decimation != 1))) {
            out.error(b.where, "'" + b.name + "' declared an invalid rate change (plugin error)");
            continue;
        }
        bool outputs_ok = true;
        for (std::size_t p = 0; p < b.outputs.size(); ++p) {
            StreamInfo& s = b.outputs[p];
            if (first_input && spec.changes_rate &&
                same_rate(s.sample_rate_hz, first_input->sample_rate_hz))
                s.sample_rate_hz =
                    first_input->sample_rate_hz * b.rate.interpolation / b.rate.decimation;
            // A fixed-ratio block makes ceil(n U / D) samples of n (spec.hpp, Production).
            if (first_input && first_input->length && s.length == first_input->length &&
                spec.production == Production::fixed_ratio &&
                (b.rate.interpolation != 1 || b.rate.decimation != 1))
                s.length = (*first_input->length * b.rate.interpolation + b.rate.decimation - 1) /
                           b.rate.decimation;
            if (!(s.sample_rate_hz > 0) || !std::isfinite(s.sample_rate_hz)) {
                out.error(b.where,
                          "'" + b.name + "' output '" + b.output_ports[p].name +
                              "' has no valid sample rate (" + rate_text(s.sample_rate_hz) + ")",
                          spec.kind() == BlockKind::source
                              ? "set the source's sample rate parameter"
                              : "");
                outputs_ok = false;
            }
            if (!s.is_uniform() && b.rate.interpolation != 1) {
                out.error(b.where, "'" + b.name + "' cannot interpolate an irregular stream",
                          "resample the stream onto a uniform grid first");
                outputs_ok = false;
            }
            if (s.name.empty()) s.name = b.name + "." + b.output_ports[p].name;
        }
        if (!outputs_ok) continue;
        b.block = std::move(instance);
        usable[i] = true;
    }
    if (!out.empty()) throw GraphError(std::move(out));
    plan.document = std::move(document);
    return plan;
}

} // namespace sensorflow::runtime
