#include "runtime/graph_document.hpp"

#include "runtime/nearest_name.hpp"
#include "runtime/toml_value.hpp"

#include <toml++/toml.h>

#include <algorithm>
#include <cctype>
#include <cerrno>
#include <cstring>
#include <fstream>
#include <sstream>

namespace sensorflow::runtime {

namespace fs = std::filesystem;

namespace {

// A graph or parameter file is text of human size: a device (/dev/zero), a FIFO that never ends
// or a data file given by mistake stops being read at this size instead of filling memory.
constexpr std::size_t max_graph_file_bytes = 16u << 20;

std::optional<std::string> read_graph_text(const fs::path& file, const SourceLocation& where,
                                           Diagnostics& out) {
    std::error_code ec;
    if (fs::is_directory(file, ec)) {
        out.error(where, "'" + file.string() + "' is a folder, not a TOML file",
                  "give the path of a .toml file");
        return std::nullopt;
    }
    std::ifstream in(file, std::ios::binary);
    if (!in) {
        out.error(where, "cannot read '" + file.string() + "': " + std::strerror(errno));
        return std::nullopt;
    }
    std::string text;
    char buf[65536];
    while (in.read(buf, sizeof buf) || in.gcount() > 0) {
        text.append(buf, static_cast<std::size_t>(in.gcount()));
        if (text.size() > max_graph_file_bytes) {
            out.error(where,
                      "'" + file.string() + "' is longer than " +
                          std::to_string(max_graph_file_bytes >> 20) +
                          " MiB: not a graph or parameter file",
                      "give the .toml file (data files are read by source blocks)");
            return std::nullopt;
        }
    }
    return text;
}

} // namespace

namespace {

const std::vector<std::string> top_level_keys = {"graph", "blocks"};
const std::vector<std::string> graph_keys = {"name",           "description", "connections",
                                             "chunk_size",     "plugin_path", "include",
                                             "strict_missing", "prerequisite"};

bool is_identifier(std::string_view s) {
    if (s.empty() || !(std::isalpha(static_cast<unsigned char>(s[0])) || s[0] == '_')) return false;
    for (char c : s)
        if (!(std::isalnum(static_cast<unsigned char>(c)) || c == '_')) return false;
    return true;
}

SourceLocation shifted(const SourceLocation& where, std::size_t offset) {
    SourceLocation at = where;
    if (at.line != 0) at.column += static_cast<std::uint32_t>(offset) + 1; // +1: opening quote
    return at;
}

std::string trim(std::string_view s, std::size_t& offset) {
    std::size_t b = 0, e = s.size();
    while (b < e && std::isspace(static_cast<unsigned char>(s[b]))) ++b;
    while (e > b && std::isspace(static_cast<unsigned char>(s[e - 1]))) --e;
    offset += b;
    return std::string(s.substr(b, e - b));
}

void read_graph_table(const toml::table& graph, GraphDocument& doc, const std::string& file,
                      Diagnostics& out) {
    for (auto&& [key, node] : graph) {
        const std::string k(key.str());
        const SourceLocation where = location_of(key.source(), file);
        if (k == "name" || k == "description") {
            if (!node.is_string()) {
                out.error(location_of(node.source(), file), "graph." + k + " must be a string");
                continue;
            }
            (k == "name" ? doc.name : doc.description) = node.as_string()->get();
        } else if (k == "connections") {
            const toml::array* list = node.as_array();
            if (!list) {
                out.error(location_of(node.source(), file),
                          "graph.connections must be an array of strings",
                          "write connections = [\"source.out -> sink.in\"]");
                continue;
            }
            for (const toml::node& item : *list) {
                const SourceLocation at = location_of(item.source(), file);
                if (!item.is_string()) {
                    out.error(at, "a connection must be a string like \"a.out -> b.in\"");
                    continue;
                }
                for (Connection& c : parse_connection(item.as_string()->get(), at, out))
                    doc.connections.push_back(std::move(c));
            }
        } else if (k == "chunk_size") {
            doc.chunk_size = to_value(node, file);
        } else if (k == "prerequisite") {
            if (!node.is_string()) {
                out.error(location_of(node.source(), file), "graph.prerequisite must be a string",
                          "say what to run first, e.g. \"sensorflow run graphs/x.toml --out "
                          "results (it writes results/y.csv)\"");
                continue;
            }
            doc.prerequisite = node.as_string()->get();
        } else if (k == "strict_missing") {
            if (!node.is_boolean()) {
                out.error(location_of(node.source(), file),
                          "graph.strict_missing must be true or false",
                          "strict_missing = true makes any missing sample an error");
                continue;
            }
            doc.strict_missing = node.as_boolean()->get();
        } else if (k == "include") {
            const Value files = to_value(node, file);
            auto add = [&](const Value& v) {
                if (!v.is_string()) {
                    out.error(v.where(), "graph.include entries must be file names (strings)");
                    return;
                }
                fs::path p = v.as_string();
                doc.includes.emplace_back(p.is_absolute() ? p : doc.file.parent_path() / p,
                                          v.where());
            };
            if (files.is_array())
                for (const Value& v : files.as_array()) add(v);
            else
                add(files);
        } else if (k == "plugin_path") {
            const Value paths = to_value(node, file);
            const fs::path base = doc.file.parent_path();
            auto add = [&](const Value& v) {
                if (!v.is_string()) {
                    out.error(v.where(), "graph.plugin_path entries must be strings");
                    return;
                }
                fs::path p = v.as_string();
                doc.plugin_path.push_back(p.is_absolute() ? p : base / p);
                doc.plugin_path_where.push_back(v.where());
            };
            if (paths.is_array())
                for (const Value& v : paths.as_array()) add(v);
            else
                add(paths);
        } else {
            out.error(where, "unknown key 'graph." + k + "'", suggestion(k, graph_keys));
        }
    }
}

void read_blocks_table(const toml::table& blocks, GraphDocument& doc, const std::string& file,
                       Diagnostics& out) {
    for (auto&& [key, node] : blocks) {
        BlockEntry entry;
        entry.name = std::string(key.str());
        entry.where = location_of(key.source(), file);
        if (!is_identifier(entry.name))
            out.error(entry.where, "block name '" + entry.name + "' is not an identifier",
                      "use letters, digits and '_', starting with a letter");
        const toml::table* table = node.as_table();
        if (!table) {
            out.error(location_of(node.source(), file),
                      "blocks." + entry.name + " must be a table with a 'type'",
                      "write [blocks." + entry.name + "] followed by type = \"...\"");
            continue;
        }
        bool has_type = false;
        for (auto&& [pkey, pnode] : *table) {
            const std::string name(pkey.str());
            if (name == "type") {
                has_type = true;
                entry.type_where = location_of(pnode.source(), file);
                if (pnode.is_string())
                    entry.type = pnode.as_string()->get();
                else
                    out.error(entry.type_where, "the block type must be a string",
                              "write type = \"gain\"");
                continue;
            }
            entry.params.push_back(
                {name, location_of(pkey.source(), file), to_value(pnode, file), false, {}});
        }
        if (!has_type)
            out.error(entry.where, "block '" + entry.name + "' has no type",
                      "add type = \"...\" (see `sensorflow blocks`)");
        doc.blocks.push_back(std::move(entry));
    }
}

// No [graph] table, and either a calibration table or only [blocks.NAME] tables without a type.
bool is_parameter_file(const toml::table& root) {
    if (root.contains("graph")) return false;
    if (root.contains("temperature_calibration")) return true;
    const toml::table* blocks = root["blocks"].as_table();
    if (!blocks || blocks->empty() || root.size() != 1) return false;
    for (auto&& [name, block] : *blocks)
        if (!block.is_table() || block.as_table()->contains("type")) return false;
    return true;
}

} // namespace

BlockEntry* GraphDocument::find_block(std::string_view name) {
    for (BlockEntry& b : blocks)
        if (b.name == name) return &b;
    return nullptr;
}
const BlockEntry* GraphDocument::find_block(std::string_view name) const {
    return const_cast<GraphDocument*>(this)->find_block(name);
}

std::string fnv1a_hex(std::string_view bytes) {
    std::uint64_t h = 14695981039346656037ull;
    for (unsigned char c : bytes) {
        h ^= c;
        h *= 1099511628211ull;
    }
    char buf[17];
    std::snprintf(buf, sizeof buf, "%016llx", static_cast<unsigned long long>(h));
    return buf;
}

std::vector<Connection> parse_connection(const std::string& text, const SourceLocation& where,
                                         Diagnostics& out) {
    std::vector<PortRef> endpoints;
    std::size_t start = 0;
    bool ok = true;
    while (true) {
        const std::size_t arrow = text.find("->", start);
        const std::size_t end = arrow == std::string::npos ? text.size() : arrow;
        std::size_t offset = start;
        const std::string item = trim(std::string_view(text).substr(start, end - start), offset);
        PortRef ref;
        ref.where = shifted(where, offset);
        const std::size_t dot = item.find('.');
        ref.block = item.substr(0, dot);
        if (dot != std::string::npos) ref.port = item.substr(dot + 1);
        if (!is_identifier(ref.block) || (dot != std::string::npos && !is_identifier(ref.port))) {
            out.error(ref.where,
                      item.empty() ? "empty endpoint in connection \"" + text + "\""
                                   : "'" + item + "' is not a block or block.port name",
                      "write connections as \"block.port -> block.port\"");
            ok = false;
        }
        endpoints.push_back(std::move(ref));
        if (arrow == std::string::npos) break;
        start = arrow + 2;
    }
    if (ok && endpoints.size() < 2) {
        out.error(where, "connection \"" + text + "\" has no '->'", "write \"a.out -> b.in\"");
        ok = false;
    }
    std::vector<Connection> result;
    if (!ok) return result;
    for (std::size_t i = 0; i + 1 < endpoints.size(); ++i) {
        PortRef from = endpoints[i], to = endpoints[i + 1];
        // In a chain "a -> b.x -> c" the middle block's named port is an input on the left
        // edge; on the right edge the block feeds out through its only output.
        if (i > 0) from.port.clear();
        result.push_back({std::move(from), std::move(to)});
    }
    return result;
}

GraphDocument parse_graph_document(const std::string& text, const fs::path& file,
                                   Diagnostics& out) {
    GraphDocument doc;
    doc.file = file;
    doc.content_hash = fnv1a_hex(text);
    const std::string name = file.string();
    toml::table root;
    try {
        root = toml::parse(text, name);
    } catch (const toml::parse_error& e) {
        out.error(location_of(e.source(), name), "malformed TOML: " + std::string(e.description()),
                  "check the syntax near this place (quotes, brackets, '=')");
        return doc;
    }
    if (is_parameter_file(root)) {
        out.error({name, 1, 1},
                  "this is a parameter file (what calibration and identification sinks write), "
                  "not a graph",
                  root.contains("temperature_calibration")
                      ? "temperature_correction reads it: calibration = \"" + name + "\""
                      : "merge it into the graph it is for: --include " + name);
        return doc;
    }
    for (auto&& [key, node] : root) {
        const std::string k(key.str());
        const SourceLocation where = location_of(key.source(), name);
        if (k == "graph" && node.is_table()) {
            doc.graph_where = where;
            read_graph_table(*node.as_table(), doc, name, out);
        } else if (k == "blocks" && node.is_table()) {
            read_blocks_table(*node.as_table(), doc, name, out);
        } else if (k == "graph" || k == "blocks") {
            out.error(where, "'" + k + "' must be a table", "write [" + k + "]");
        } else {
            out.error(where, "unknown top-level key '" + k + "'",
                      std::string(suggestion(k, top_level_keys)) +
                          (nearest_name(k, top_level_keys).empty()
                               ? "; blocks go in [blocks.NAME] tables, settings in [graph]"
                               : ""));
        }
    }
    if (doc.blocks.empty() && out.empty())
        out.error({name, 1, 1}, "the graph has no blocks",
                  "add blocks as [blocks.NAME] tables with a type = \"...\"");
    return doc;
}

GraphDocument load_graph_document(const fs::path& file, Diagnostics& out) {
    std::error_code ec;
    if (!fs::exists(file, ec)) {
        out.error({file.string(), 0, 0}, "graph file not found");
        return {};
    }
    if (fs::is_directory(file, ec)) {
        out.error({file.string(), 0, 0}, "this is a folder, not a graph file",
                  "give the path of a .toml file");
        return {};
    }
    const std::optional<std::string> text = read_graph_text(file, {file.string(), 0, 0}, out);
    if (!text) return {};
    return parse_graph_document(*text, file, out);
}

namespace {
void set_parameter(BlockEntry& entry, ParamEntry param) {
    for (ParamEntry& p : entry.params)
        if (p.name == param.name) {
            p = std::move(param);
            return;
        }
    entry.params.push_back(std::move(param));
}

// An included file's table merges into the graph's table of the same name, key by key (tables
// recursively), so that `[blocks.kf.model] noise = [...]` from an identification sets the model's
// noise and keeps the signal components the graph states. Any other value replaces.
Value merged(const Value& base, const Value& update) {
    if (base.kind() != Value::Kind::table || update.kind() != Value::Kind::table) return update;
    Value::Table out = base.as_table();
    for (const auto& [key, value] : update.as_table()) {
        const std::string& name = key; // a structured binding cannot be captured before C++20
        auto it =
            std::find_if(out.begin(), out.end(), [&](const auto& e) { return e.first == name; });
        if (it == out.end())
            out.emplace_back(key, value);
        else
            it->second = merged(it->second, value);
    }
    return Value(std::move(out), update.where());
}

// `value` with the element at `steps` (".key", "[i]", in any sequence) replaced by `leaf`;
// `problem` says what does not exist (with the nearest key).
Value replaced_inside(const Value& value, const std::string& steps, const Value& leaf,
                      std::string& problem) {
    if (steps.empty()) return leaf;
    if (steps[0] == '[') {
        const std::size_t close = steps.find(']');
        std::size_t index = 0;
        bool number = close != std::string::npos && close > 1;
        for (std::size_t i = 1; number && i < close; ++i)
            number = std::isdigit(static_cast<unsigned char>(steps[i])) != 0;
        if (number) index = std::stoul(steps.substr(1, close - 1));
        if (!number || !value.is_array() || index >= value.as_array().size()) {
            problem = !number ? "'" + steps + "': an index is [0], [1], ..."
                              : "no element " + steps.substr(0, close + 1) + " (" +
                                    (value.is_array()
                                         ? std::to_string(value.as_array().size()) + " elements"
                                         : std::string("not an array")) +
                                    ")";
            return value;
        }
        Value::Array items = value.as_array();
        items[index] = replaced_inside(items[index], steps.substr(close + 1), leaf, problem);
        return Value(std::move(items), value.where());
    }
    const std::size_t start = steps[0] == '.' ? 1 : 0;
    const std::size_t end = steps.find_first_of(".[", start);
    const std::string key = steps.substr(start, end == std::string::npos ? end : end - start);
    const std::string rest = end == std::string::npos ? std::string() : steps.substr(end);
    if (!value.is_table() || !value.find(key)) {
        std::vector<std::string> keys;
        if (value.is_table())
            for (const auto& [k, v] : value.as_table()) keys.push_back(k);
        problem = "no key '" + key + "' here" +
                  (keys.empty() ? std::string(" (not a table)") : "; " + suggestion(key, keys));
        return value;
    }
    Value::Table fields = value.as_table();
    for (auto& [k, v] : fields)
        if (k == key) v = replaced_inside(v, rest, leaf, problem);
    return Value(std::move(fields), value.where());
}

void merge_parameter(BlockEntry& entry, ParamEntry param) {
    for (ParamEntry& p : entry.params)
        if (p.name == param.name) {
            param.value = merged(p.value, param.value);
            p = std::move(param);
            return;
        }
    entry.params.push_back(std::move(param));
}

std::vector<std::string> block_names(const GraphDocument& doc) {
    std::vector<std::string> names;
    for (const BlockEntry& b : doc.blocks) names.push_back(b.name);
    return names;
}

void merge_fragment(GraphDocument& doc, const fs::path& path, const SourceLocation& named_at,
                    Diagnostics& out) {
    std::error_code ec;
    if (!fs::exists(path, ec)) {
        out.error(named_at, "included file '" + path.string() + "' not found",
                  "it is written by the graph that computes these parameters (a calibration or "
                  "identification graph): run that graph first");
        return;
    }
    const std::optional<std::string> text = read_graph_text(path, named_at, out);
    if (!text) return;
    const std::string name = path.string();
    toml::table root;
    try {
        root = toml::parse(*text, name);
    } catch (const toml::parse_error& e) {
        out.error(location_of(e.source(), name), "malformed TOML: " + std::string(e.description()));
        return;
    }
    for (auto&& [key, node] : root) {
        const SourceLocation where = location_of(key.source(), name);
        if (key.str() != "blocks" || !node.is_table()) {
            out.error(where, "an included file holds only [blocks.NAME] tables of parameters");
            continue;
        }
        for (auto&& [block, params] : *node.as_table()) {
            const SourceLocation block_where = location_of(block.source(), name);
            BlockEntry* entry = doc.find_block(block.str());
            if (!entry) {
                out.error(block_where, "the graph has no block '" + std::string(block.str()) + "'",
                          suggestion(block.str(), block_names(doc)));
                continue;
            }
            if (!params.is_table()) {
                out.error(block_where, "blocks." + std::string(block.str()) + " must be a table");
                continue;
            }
            for (auto&& [pkey, pnode] : *params.as_table()) {
                if (pkey.str() == "type") {
                    out.error(location_of(pkey.source(), name),
                              "an included file sets parameters, not block types");
                    continue;
                }
                merge_parameter(*entry, {std::string(pkey.str()), location_of(pkey.source(), name),
                                         to_value(pnode, name), false, path.parent_path()});
            }
        }
    }
}
} // namespace

void apply_includes(GraphDocument& doc, const std::vector<fs::path>& extra, Diagnostics& out) {
    for (const auto& [path, where] : doc.includes) merge_fragment(doc, path, where, out);
    for (const fs::path& path : extra)
        merge_fragment(doc, path, {"--include " + path.string(), 0, 0}, out);
}

void apply_overrides(GraphDocument& doc, const std::vector<std::string>& assignments,
                     Diagnostics& out) {
    for (const std::string& assignment : assignments) {
        const SourceLocation where{"--set " + assignment, 0, 0};
        const std::size_t eq = assignment.find('=');
        const std::string path = eq == std::string::npos ? assignment : assignment.substr(0, eq);
        const std::size_t dot = path.find('.');
        if (eq == std::string::npos || dot == std::string::npos) {
            out.error(where, "an override must look like block.param=value",
                      "e.g. --set lp.cutoff_hz=5");
            continue;
        }
        const std::string block = path.substr(0, dot), param = path.substr(dot + 1);
        const std::string text = assignment.substr(eq + 1);
        if (text.find_first_of("\n\r") != std::string::npos) {
            out.error(where, "the value of --set " + path + " runs over more than one line",
                      "give one value per --set (repeat --set for more)");
            continue;
        }
        Value value;
        try {
            const toml::table t = toml::parse("v = " + text);
            value = to_value(*t.get("v"), where.file);
        } catch (const toml::parse_error&) {
            value = Value(text); // a bare word: a string, so paths need no quotes
        }
        value.set_where(where);
        if (block == "graph") {
            if (param == "chunk_size")
                doc.chunk_size = value;
            else if (param == "strict_missing" && value.is_bool())
                doc.strict_missing = value.as_bool();
            else
                out.error(where,
                          "only graph.chunk_size and graph.strict_missing (true or false) can be "
                          "set from the command line");
            continue;
        }
        BlockEntry* entry = doc.find_block(block);
        if (!entry) {
            out.error(where, "no block named '" + block + "' in the graph",
                      suggestion(block, block_names(doc)));
            continue;
        }
        if (param == "type") {
            if (value.is_string()) {
                entry->type = value.as_string();
                entry->type_where = where;
            } else {
                out.error(where, "the block type must be a string");
            }
            continue;
        }
        std::error_code ec;
        const std::size_t nested = param.find_first_of(".[");
        if (nested == std::string::npos) {
            set_parameter(*entry, {param, where, value, true, fs::current_path(ec)});
            continue;
        }
        // block.param.key[i].key...: one value inside a table parameter (a model's component).
        const std::string head = param.substr(0, nested);
        ParamEntry* existing = nullptr;
        for (ParamEntry& p : entry->params)
            if (p.name == head) existing = &p;
        if (!existing) {
            std::vector<std::string> names;
            for (const ParamEntry& p : entry->params) names.push_back(p.name);
            out.error(where,
                      "block '" + block + "' sets no parameter '" + head + "' to set '" +
                          param.substr(nested) + "' inside",
                      suggestion(head, names));
            continue;
        }
        std::string problem;
        Value replaced = replaced_inside(existing->value, param.substr(nested), value, problem);
        if (!problem.empty()) {
            out.error(where, "--set " + path + ": " + problem);
            continue;
        }
        existing->value = std::move(replaced);
    }
}

} // namespace sensorflow::runtime
