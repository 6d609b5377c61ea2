// A graph file as written: blocks, their parameters and the connections, each with its place in
// the file. Nothing here knows about plugins; checking against block specs is the planner's job.
#pragma once

#include "runtime/diagnostics.hpp"

#include <sensorflow/value.hpp>

#include <filesystem>
#include <optional>
#include <string>
#include <vector>

namespace sensorflow::runtime {

struct ParamEntry {
    std::string name;
    SourceLocation key_where;
    Value value;
    bool from_command_line = false;
    /// Folder that a relative input path in this value is relative to (empty: the graph's).
    std::filesystem::path relative_to;
};

struct BlockEntry {
    std::string name;
    std::string type;
    SourceLocation where;      ///< the block's table header
    SourceLocation type_where; ///< its `type = ...`
    std::vector<ParamEntry> params;
};

struct PortRef {
    std::string block;
    std::string port; ///< empty: the block's only port on that side
    SourceLocation where;
};

struct Connection {
    PortRef from, to;
};

struct GraphDocument {
    std::filesystem::path file;
    std::string content_hash; ///< of the file's bytes (hex FNV-1a 64), for provenance
    std::string name;
    std::string description;
    std::vector<BlockEntry> blocks;
    std::vector<Connection> connections;
    std::optional<Value> chunk_size;
    bool strict_missing = false; ///< any missing sample fails the run
    /// What to run first, for a graph that reads another graph's output: shown as the hint of
    /// every "not found" error and every error without a hint of its own.
    std::string prerequisite;
    std::vector<std::filesystem::path> plugin_path; ///< resolved against the file's folder
    std::vector<SourceLocation> plugin_path_where;  ///< where each entry is written
    /// Parameter fragments to merge, resolved against the file's folder, with where each is named.
    std::vector<std::pair<std::filesystem::path, SourceLocation>> includes;
    SourceLocation graph_where;

    BlockEntry* find_block(std::string_view name);
    const BlockEntry* find_block(std::string_view name) const;
};

/// Reads and parses a graph file; syntax and structure errors go to `out`.
GraphDocument load_graph_document(const std::filesystem::path& file, Diagnostics& out);

/// Same, from text (tests, and graphs embedded in the executable).
GraphDocument parse_graph_document(const std::string& text, const std::filesystem::path& file,
                                   Diagnostics& out);

/// Applies `block.param=value` overrides (value in TOML syntax; bare words are strings).
void apply_overrides(GraphDocument& doc, const std::vector<std::string>& assignments,
                     Diagnostics& out);

/// Merges parameter fragments: files of [blocks.NAME] tables whose values override the graph's
/// (as written by calibration and identification sinks). The graph's own `include` list comes
/// first, then `extra` (--include); a missing file is an error at the place that names it.
void apply_includes(GraphDocument& doc, const std::vector<std::filesystem::path>& extra,
                    Diagnostics& out);

/// Parses "a.out -> b.in" (or a chain "a -> b -> c"); errors point inside the string.
std::vector<Connection> parse_connection(const std::string& text, const SourceLocation& where,
                                         Diagnostics& out);

std::string fnv1a_hex(std::string_view bytes);

} // namespace sensorflow::runtime
