// A UDP socket bound to, or aimed at, "address:port" (IPv4 or IPv6, names resolved).
#pragma once

#include <sensorflow/sdk.hpp>

#include <cerrno>
#include <cstring>
#include <netdb.h>
#include <string>
#include <sys/socket.h>
#include <unistd.h>

namespace sensorflow::live {

/// A UDP socket, bound to the address (a source) or connected to it (a sink, which then sends
/// with send()). ConfigError at `where` when the address does not resolve or the port is taken.
inline int open_udp_socket(const std::string& address, int port, bool bind_it,
                           const SourceLocation& where) {
    addrinfo hints{};
    hints.ai_family = AF_UNSPEC;
    hints.ai_socktype = SOCK_DGRAM;
    hints.ai_flags = bind_it ? AI_PASSIVE : 0;
    addrinfo* found = nullptr;
    const std::string service = std::to_string(port);
    if (const int rc = ::getaddrinfo(address.c_str(), service.c_str(), &hints, &found); rc != 0)
        throw ConfigError("address '" + address + "': " + ::gai_strerror(rc), where);
    std::string failure;
    for (addrinfo* a = found; a; a = a->ai_next) {
        const int fd = ::socket(a->ai_family, a->ai_socktype | SOCK_CLOEXEC, a->ai_protocol);
        if (fd < 0) {
            failure = std::strerror(errno);
            continue;
        }
        const int rc = bind_it ? ::bind(fd, a->ai_addr, a->ai_addrlen)
                               : ::connect(fd, a->ai_addr, a->ai_addrlen);
        if (rc == 0) {
            ::freeaddrinfo(found);
            return fd;
        }
        failure = std::strerror(errno);
        ::close(fd);
    }
    ::freeaddrinfo(found);
    throw ConfigError("cannot " + std::string(bind_it ? "listen on" : "send to") + " udp " +
                          address + ":" + service + ": " + failure,
                      where, bind_it ? "another program may hold the port; choose another" : "");
}

} // namespace sensorflow::live
