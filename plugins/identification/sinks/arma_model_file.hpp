// Reads an ARMA component back from a parameter file an `arma` sink wrote (or any fragment in
// the docs/models.md syntax): `[blocks.<block>.<param>]` noise = [ { type = "arma", ar = [...],
// ma = [...], variance = ... }, ... ] (or a single `white` component: ARMA(0,0)). Errors carry
// the file, line and column.
#pragma once

#include <sensorflow/identification/arma_fit.hpp>

#include <filesystem>
#include <string>

namespace sensorflow::identification {

struct ArmaFromFile {
    ArmaModel model;
    std::string block, component;
};

/// `block` empty: the file's only block. `component` empty: its only arma (or white) component.
ArmaFromFile read_arma_model_file(const std::filesystem::path& file, const std::string& block,
                                  const std::string& param, const std::string& component);

} // namespace sensorflow::identification
