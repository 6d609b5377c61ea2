// Claims the block type `gain`, which the arithmetic plugin already declares.
#include <sensorflow/sdk.hpp>

namespace {
class OtherGain final : public sensorflow::Block {
public:
    static sensorflow::BlockSpec spec() {
        return sensorflow::BlockSpec("gain", "another gain").input("in", "x").output("out", "y");
    }
    void start(sensorflow::StartContext&) override {}
    void process(sensorflow::ProcessContext&) override {}
};
} // namespace

SENSORFLOW_PLUGIN("duplicate", sensorflow::block<OtherGain>())
