// A ZeroMQ socket with its own context, bound to or connected to the block's `endpoint`
// parameter (`bind` says which): what zmq_source and zmq_sink share.
#pragma once

#include <sensorflow/sdk.hpp>

#include <zmq.hpp>

#include <string>

namespace sensorflow::live {

struct ZmqSocket {
    explicit ZmqSocket(zmq::socket_type type)
        : socket(context, type) {}
    zmq::context_t context{1};
    zmq::socket_t socket;
};

/// Binds or connects `s` to the `endpoint` parameter; ConfigError there when it cannot.
inline void open_endpoint(ZmqSocket& s, const Parameters& p) {
    const std::string endpoint = p.string("endpoint");
    const bool bind = p.boolean("bind");
    try {
        if (bind)
            s.socket.bind(endpoint);
        else
            s.socket.connect(endpoint);
    } catch (const zmq::error_t& e) {
        throw ConfigError("cannot " + std::string(bind ? "bind" : "connect to") + " '" + endpoint +
                              "': " + e.what(),
                          p.where("endpoint"));
    }
}

} // namespace sensorflow::live
