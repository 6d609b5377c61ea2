// A plugin whose block declaration throws: the loader records it as failed and goes on.
#include <sensorflow/sdk.hpp>

#include <stdexcept>

namespace {
class Broken final : public sensorflow::Block {
public:
    static sensorflow::BlockSpec spec() { throw std::runtime_error("spec exploded"); }
    void start(sensorflow::StartContext&) override {}
    void process(sensorflow::ProcessContext&) override {}
};
} // namespace

SENSORFLOW_PLUGIN("throwing", sensorflow::block<Broken>())
