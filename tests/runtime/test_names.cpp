// Nearest-name suggestions and connection parsing.
#include "runtime/graph_document.hpp"
#include "runtime/nearest_name.hpp"

#include <doctest/doctest.h>

using namespace sensorflow::runtime;

TEST_CASE("edit distance and nearest names") {
    CHECK(edit_distance("gain", "gain") == 0);
    CHECK(edit_distance("gian", "gain") == 1); // transposition
    CHECK(edit_distance("butterwoth", "butterworth") == 1);
    CHECK(nearest_name("cutoff", {"cutoff_hz", "order"}) == "cutoff_hz");
    CHECK(nearest_name("xyz", {"gain", "offset"}).empty());
    CHECK(suggestion("sinne", {"sine", "step"}) == "did you mean 'sine'?");
}

TEST_CASE("connection strings, chains and their errors") {
    Diagnostics d;
    auto c = parse_connection("a.out -> b -> c.in", {"g.toml", 3, 10}, d);
    REQUIRE(d.empty());
    REQUIRE(c.size() == 2);
    CHECK(c[0].from.block == "a");
    CHECK(c[0].from.port == "out");
    CHECK(c[0].to.block == "b");
    CHECK(c[1].from.block == "b");
    CHECK(c[1].from.port.empty());
    CHECK(c[1].to.port == "in");
    CHECK(c[1].to.where.column == 10 + 1 + 14);
    parse_connection("a.out", {"g.toml", 1, 1}, d);
    parse_connection("a.out -> 9b", {"g.toml", 1, 1}, d);
    parse_connection(" -> b", {"g.toml", 1, 1}, d);
    CHECK(d.size() == 3);
}
