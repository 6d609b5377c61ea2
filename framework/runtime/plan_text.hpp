// Human-readable views of a plan: the resolved plan (`validate`, `run --dry-run`), block
// documentation (`blocks`, `describe`) and Graphviz (`dot`).
#pragma once

#include "runtime/plan.hpp"
#include "runtime/plugin_registry.hpp"

#include <ostream>

namespace sensorflow::runtime {

void print_plan(const Plan& plan, std::ostream& out);
void print_block_list(const PluginRegistry& registry, std::ostream& out);
void print_block_spec(const RegisteredBlock& block, std::ostream& out);
void write_dot(const Plan& plan, std::ostream& out);

} // namespace sensorflow::runtime
