#include "arma_model_file.hpp"

#include <sensorflow/errors.hpp>

#include <cmath>
#include <toml++/toml.h>

namespace sensorflow::identification {
namespace {

SourceLocation at(const toml::source_region& r, const std::filesystem::path& file) {
    SourceLocation l;
    l.file = file.string();
    l.line = r.begin.line;
    l.column = r.begin.column;
    return l;
}

std::vector<double> numbers(const toml::table& t, const char* key,
                            const std::filesystem::path& file) {
    std::vector<double> out;
    const toml::node* node = t.get(key);
    if (!node) return out;
    const toml::array* a = node->as_array();
    if (!a)
        throw ConfigError(std::string(key) + " must be a list of numbers",
                          at(node->source(), file));
    for (const toml::node& item : *a) {
        const auto v = item.value<double>();
        if (!v || !std::isfinite(*v))
            throw ConfigError(std::string(key) + " must hold finite numbers",
                              at(item.source(), file));
        out.push_back(*v);
    }
    return out;
}

} // namespace

ArmaFromFile read_arma_model_file(const std::filesystem::path& file, const std::string& block,
                                  const std::string& param, const std::string& component) {
    toml::table doc;
    try {
        doc = toml::parse_file(file.string());
    } catch (const toml::parse_error& e) {
        throw ConfigError(std::string(e.description()), at(e.source(), file));
    } catch (const std::exception& e) {
        throw ConfigError("cannot read model file '" + file.string() + "': " + e.what());
    }
    SourceLocation file_at;
    file_at.file = file.string();
    const toml::table* blocks = doc["blocks"].as_table();
    if (!blocks || blocks->empty())
        throw ConfigError("model file '" + file.string() + "' has no [blocks.<name>] table",
                          file_at, "give the file an arma sink wrote");
    ArmaFromFile out;
    const toml::table* b = nullptr;
    if (block.empty()) {
        if (blocks->size() != 1)
            throw ConfigError("model file '" + file.string() + "' configures several blocks",
                              file_at, "say which with validate_block");
        out.block = std::string(blocks->begin()->first.str());
        b = blocks->begin()->second.as_table();
    } else {
        out.block = block;
        b = (*blocks)[block].as_table();
        if (!b)
            throw ConfigError("model file '" + file.string() + "' has no [blocks." + block + "]",
                              file_at);
    }
    const toml::table* model = b ? (*b)[param].as_table() : nullptr;
    if (!model)
        throw ConfigError("model file '" + file.string() + "': [blocks." + out.block +
                              "] has no model table '" + param + "'",
                          file_at);
    const toml::array* noise = (*model)["noise"].as_array();
    if (!noise)
        throw ConfigError("model file '" + file.string() + "': the model has no noise list",
                          at(model->source(), file));
    const toml::table* found = nullptr;
    for (const toml::node& item : *noise) {
        const toml::table* c = item.as_table();
        if (!c) continue;
        const std::string type = (*c)["type"].value_or(std::string());
        const std::string name = (*c)["name"].value_or(type);
        if (type != "arma" && type != "white") continue;
        if (!component.empty() && name != component) continue;
        if (found)
            throw ConfigError("model file '" + file.string() + "' holds several ARMA components",
                              at(c->source(), file), "say which with validate_component");
        found = c;
        out.component = name;
    }
    if (!found)
        throw ConfigError("model file '" + file.string() + "' holds no arma component" +
                              (component.empty() ? std::string() : " named '" + component + "'"),
                          at(noise->source(), file));
    const toml::table& c = *found;
    if (c.contains("phi") || c.contains("poles"))
        throw ConfigError("validation reads arma components given by ar/ma coefficients",
                          at(c.source(), file));
    out.model.coefficients.ar = numbers(c, "ar", file);
    out.model.coefficients.ma = numbers(c, "ma", file);
    if (auto v = c["variance"].value<double>())
        out.model.sigma2 = *v;
    else if (auto s = c["sigma"].value<double>())
        out.model.sigma2 = *s * *s;
    else
        throw ConfigError("the arma component states no variance", at(c.source(), file));
    if (!(out.model.sigma2 > 0.0) || !std::isfinite(out.model.sigma2))
        throw ConfigError("the arma component's variance must be finite and > 0",
                          at(c.source(), file));
    // The sink writes ar = [0.0] for a pure MA; drop trailing zero AR terms.
    while (!out.model.coefficients.ar.empty() && out.model.coefficients.ar.back() == 0.0)
        out.model.coefficients.ar.pop_back();
    return out;
}

} // namespace sensorflow::identification
