#include "array_graph.hpp"

#include "runtime/nearest_name.hpp"

#include <algorithm>
#include <set>

namespace sensorflow::python {

namespace rt = sensorflow::runtime;

std::string output_block_name(const std::string& stream) {
    return "output:" + stream;
}

namespace {

const rt::ParamEntry* find_param(const rt::BlockEntry& block, std::string_view name) {
    for (const rt::ParamEntry& p : block.params)
        if (p.name == name) return &p;
    return nullptr;
}

std::vector<std::string> block_names(const rt::GraphDocument& doc) {
    std::vector<std::string> names;
    for (const rt::BlockEntry& b : doc.blocks) names.push_back(b.name);
    return names;
}

// The ports the graph reads from `block`, in the order first used.
std::vector<std::string> ports_used(const rt::GraphDocument& doc, const std::string& block) {
    std::vector<std::string> used;
    for (const rt::Connection& c : doc.connections)
        if (c.from.block == block && std::find(used.begin(), used.end(), c.from.port) == used.end())
            used.push_back(c.from.port);
    return used;
}

// What the replaced source said about its data: its rate, and units by column or stream.
void take_defaults(const rt::BlockEntry& source, FeedLayout& layout) {
    if (layout.sample_rate_hz == 0.0)
        if (const rt::ParamEntry* rate = find_param(source, "sample_rate_hz");
            rate && rate->value.is_number())
            layout.sample_rate_hz = rate->value.as_real();
    const rt::ParamEntry* columns = find_param(source, "columns");
    const rt::ParamEntry* units = find_param(source, "units");
    const rt::ParamEntry* stream_units = find_param(source, "stream_units");
    const rt::ParamEntry* unit = find_param(source, "unit");
    for (FeedPort& port : layout.ports) {
        if (!port.unit.empty()) continue;
        if (unit && unit->value.is_string() && layout.ports.size() == 1)
            port.unit = unit->value.as_string();
        if (columns && units && columns->value.is_array() && units->value.is_array()) {
            const auto& names = columns->value.as_array();
            const auto& unit_list = units->value.as_array();
            for (std::size_t i = 0; i < names.size() && i < unit_list.size(); ++i)
                if (names[i].is_string() && names[i].as_string() == port.name &&
                    unit_list[i].is_string())
                    port.unit = unit_list[i].as_string();
        }
        if (stream_units && stream_units->value.is_table())
            if (const Value* u = stream_units->value.find(port.name); u && u->is_string())
                port.unit = u->as_string();
    }
}

// Puts an array_input in place of the source block the request names.
void replace_source(rt::GraphDocument& doc, ArrayInputRequest& request, Bindings& bindings,
                    rt::Diagnostics& out) {
    const SourceLocation asked{"inputs", 0, 0};
    rt::BlockEntry* block = doc.find_block(request.block);
    if (!block) {
        out.error(asked, "the graph has no block '" + request.block + "' to feed arrays to" +
                             in_parentheses(rt::suggestion(request.block, block_names(doc))));
        return;
    }
    for (const rt::Connection& c : doc.connections)
        if (c.to.block == request.block) {
            out.error(c.to.where,
                      "'" + request.block + "' has an input (" + c.from.block +
                          "), so arrays cannot replace it: only a source can be fed arrays",
                      "feed the source at the start of this chain instead");
            return;
        }
    FeedLayout& layout = request.layout;
    const std::vector<std::string> used = ports_used(doc, request.block);
    if (layout.ports.size() == 1 && layout.ports[0].name.empty()) {
        if (used.size() > 1) {
            std::string list;
            for (const std::string& p : used) list += (list.empty() ? "" : ", ") + p;
            out.error(block->where,
                      "the graph reads " + std::to_string(used.size()) + " ports of '" +
                          request.block + "' (" + list + "), and one array was given",
                      "give a dict of arrays by port: {\"" + request.block + "\": {\"" + used[0] +
                          "\": ..., ...}}");
            return;
        }
        layout.ports[0].name = used.empty() || used[0].empty() ? "out" : used[0];
    }
    take_defaults(*block, layout);
    if (layout.sample_rate_hz == 0.0)
        out.error(block->where, "'" + request.block + "': the arrays' sample rate is not known",
                  "give it: run(..., sample_rate_hz=...), or timestamps: time=...");

    Value::Array scalar_ports;
    Value::Table streams;
    // The planner orders ports as array_input declares them: scalar ones, then multichannel;
    // the feed's columns are in the layout's order, so the program must give them so.
    if (!std::is_partitioned(layout.ports.begin(), layout.ports.end(),
                             [](const FeedPort& p) { return p.channels.empty(); }))
        throw std::logic_error("array inputs: one-channel ports must come first");
    for (const FeedPort& port : layout.ports) {
        if (port.channels.empty()) {
            scalar_ports.emplace_back(port.name);
            continue;
        }
        Value::Array names;
        for (const std::string& c : port.channels) names.emplace_back(c);
        streams.emplace_back(port.name, Value(std::move(names)));
    }
    const std::int64_t binding = bindings.feed({request.feed, layout});
    block->type = ArrayInput::type;
    block->params.clear();
    auto set = [&](std::string name, Value value) {
        value.set_where(block->where);
        block->params.push_back({std::move(name), block->where, std::move(value), false, {}});
    };
    if (!scalar_ports.empty()) set("ports", Value(std::move(scalar_ports)));
    if (!streams.empty()) set("streams", Value(std::move(streams)));
    set("binding", Value(binding));
}

void add_output(rt::GraphDocument& doc, const std::string& stream, std::size_t k,
                std::int64_t binding, rt::Diagnostics& out) {
    const SourceLocation asked{"outputs[" + std::to_string(k) + "]", 0, 0};
    const auto dot = stream.find('.');
    rt::PortRef from{stream.substr(0, dot), dot == std::string::npos ? "" : stream.substr(dot + 1),
                     asked};
    if (!doc.find_block(from.block)) {
        out.error(asked,
                  "the graph has no block '" + from.block + "'" +
                      in_parentheses(rt::suggestion(from.block, block_names(doc))),
                  "name an output as \"block.port\", or \"block\" for a block's only output");
        return;
    }
    rt::BlockEntry sink;
    sink.name = output_block_name(stream);
    sink.type = ArrayOutput::type;
    sink.where = sink.type_where = asked;
    sink.params.push_back({"binding", asked, Value(binding, asked), false, {}});
    doc.blocks.push_back(std::move(sink));
    doc.connections.push_back({from, rt::PortRef{output_block_name(stream), "", asked}});
}

} // namespace

ArrayRun prepare_array_run(rt::GraphRequest request, rt::PluginRegistry& registry,
                           std::vector<ArrayInputRequest> inputs,
                           const std::vector<std::string>& outputs) {
    Bindings bindings; // the blocks hold what they need once started
    ArrayRun run;
    for (std::size_t k = 0; k < outputs.size(); ++k)
        run.captures.push_back(std::make_shared<Capture>());
    std::set<std::string> requested;
    request.edit = [&](rt::GraphDocument& doc, rt::Diagnostics& out) {
        for (ArrayInputRequest& input : inputs) replace_source(doc, input, bindings, out);
        for (std::size_t k = 0; k < outputs.size(); ++k) {
            if (!requested.insert(outputs[k]).second) {
                out.error({"outputs[" + std::to_string(k) + "]", 0, 0},
                          "'" + outputs[k] + "' is asked for twice");
                continue;
            }
            add_output(doc, outputs[k], k, bindings.capture(run.captures[k]), out);
        }
    };
    run.plan = rt::prepare_graph(request, registry);
    return run;
}

} // namespace sensorflow::python
