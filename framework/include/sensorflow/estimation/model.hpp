// A structural state-space model: a sum of named components, split into signal and noise groups
// (paper section 3.2). Phi and Q are block-diagonal in the components; each measurement channel's
// H row is the sum of the output rows of the components it picks; R_ij is the sum of the
// white-noise variances picked by both channels i and j.
#pragma once

#include "sensorflow/estimation/component.hpp"
#include "sensorflow/estimation/nearest_name.hpp"

#include <memory>
#include <optional>
#include <string>
#include <string_view>
#include <vector>

namespace sensorflow::estimation {

enum class Group { signal, noise };

/// One measurement row: the components it sees (all of them when the list is empty).
struct Channel {
    std::string name;
    std::vector<std::string> components;
    SourceLocation where; ///< for messages about this channel
};

struct StateRange {
    std::size_t offset = 0;
    std::size_t size = 0;
};

class Model {
public:
    Model() = default;
    Model(const Model& other) { *this = other; }
    Model& operator=(const Model& other) {
        if (this == &other) return *this;
        entries_.clear();
        for (const Entry& e : other.entries_)
            entries_.push_back({e.component->clone(), e.group, e.offset});
        channels_ = other.channels_;
        picks_ = other.picks_;
        state_size_ = other.state_size_;
        default_initial_variance_ = other.default_initial_variance_;
        where_ = other.where_;
        return *this;
    }
    Model(Model&&) noexcept = default;
    Model& operator=(Model&&) noexcept = default;

    /// Adds a copy of `component`. An empty name becomes the type name (suffixed _2, _3, ... when
    /// taken); a name already in use is a ConfigError.
    Model& add(const Component& component, Group group) {
        std::unique_ptr<Component> c = component.clone();
        if (c->name().empty()) {
            std::string name(c->type());
            for (int i = 2; find_component(name); ++i)
                name = std::string(c->type()) + "_" + std::to_string(i);
            c->set_name(name);
        } else if (find_component(c->name())) {
            throw ConfigError("two components are named '" + c->name() + "'", c->where(),
                              "give each component its own name");
        }
        if (c->name().find('.') != std::string::npos)
            throw ConfigError("component name '" + c->name() + "' must not contain '.'",
                              c->where());
        entries_.push_back({std::move(c), group, state_size_});
        state_size_ += entries_.back().component->state_size();
        rebuild_picks();
        return *this;
    }
    Model& add_signal(const Component& c) { return add(c, Group::signal); }
    Model& add_noise(const Component& c) { return add(c, Group::noise); }

    /// Several measurement rows; by default there is one channel that sees every component.
    /// Add the components first: a channel naming an unknown component is a ConfigError.
    void set_channels(std::vector<Channel> channels) {
        for (const Channel& c : channels)
            for (const auto& name : c.components) component_index(name, c.where);
        channels_ = std::move(channels);
        rebuild_picks();
    }
    const std::vector<Channel>& channels() const { return channels_; }

    std::size_t state_size() const { return state_size_; }
    std::size_t measurement_size() const { return channels_.empty() ? 1 : channels_.size(); }
    std::size_t component_count() const { return entries_.size(); }
    const Component& component(std::size_t i) const { return *entries_.at(i).component; }
    Group group(std::size_t i) const { return entries_.at(i).group; }
    StateRange states(std::size_t i) const {
        return {entries_.at(i).offset, entries_.at(i).component->state_size()};
    }
    std::optional<std::size_t> find_component(std::string_view name) const {
        for (std::size_t i = 0; i < entries_.size(); ++i)
            if (entries_[i].component->name() == name) return i;
        return std::nullopt;
    }
    /// Index of a component by name; ConfigError with the nearest name otherwise.
    std::size_t component_index(std::string_view name, const SourceLocation& where = {}) const {
        if (auto i = find_component(name)) return *i;
        std::vector<std::string> names;
        for (const Entry& e : entries_) names.push_back(e.component->name());
        throw ConfigError("the model has no component named '" + std::string(name) + "'", where,
                          did_you_mean(name, names));
    }
    StateRange states_of(std::string_view component) const {
        return states(component_index(component));
    }

    /// Qualified state names, "component.state" ("ramp.slope").
    std::vector<std::string> state_names() const {
        std::vector<std::string> names;
        for (const Entry& e : entries_)
            for (const auto& s : e.component->state_names())
                names.push_back(e.component->name() + "." + s);
        return names;
    }
    std::size_t state_index(std::string_view qualified, const SourceLocation& where = {}) const {
        const auto names = state_names();
        for (std::size_t i = 0; i < names.size(); ++i)
            if (names[i] == qualified) return i;
        throw ConfigError("the model has no state named '" + std::string(qualified) + "'", where,
                          did_you_mean(qualified, names));
    }

    bool time_varying_output() const {
        for (const Entry& e : entries_)
            if (e.component->time_varying_output()) return true;
        return false;
    }
    bool depends_on_dt() const {
        for (const Entry& e : entries_)
            if (e.component->depends_on_dt()) return true;
        return false;
    }

    /// Full (n x n) Phi and Q for sample period dt.
    void transition(double dt, MatrixRef phi, MatrixRef q) const {
        phi.setZero();
        q.setZero();
        for (const Entry& e : entries_) {
            const auto o = static_cast<Eigen::Index>(e.offset);
            const auto n = static_cast<Eigen::Index>(e.component->state_size());
            if (n == 0) continue;
            e.component->transition(dt, phi.block(o, o, n, n), q.block(o, o, n, n));
        }
    }
    /// (m x n) H at time t. Allocation-free, so filters call it per sample for time-varying H.
    void measurement_matrix(double t, MatrixRef h) const { rows_for(t, h, nullptr); }
    /// (m x n) rows that pick only the signal components: H_signal x is the signal estimate.
    void signal_matrix(double t, MatrixRef h) const {
        const Group signal = Group::signal;
        rows_for(t, h, &signal);
    }
    /// One component's contribution to one channel: a (1 x n) row, zero outside its states.
    void contribution_row(std::size_t component, double t, std::size_t channel, RowRef h) const {
        h.setZero();
        const Entry& e = entries_.at(component);
        if (!picks_.at(channel).at(component)) return;
        const auto n = static_cast<Eigen::Index>(e.component->state_size());
        if (n > 0) e.component->output_row(t, h.segment(static_cast<Eigen::Index>(e.offset), n));
    }

    /// R (m x m).
    Matrix measurement_covariance() const {
        const auto m = static_cast<Eigen::Index>(measurement_size());
        Matrix r = Matrix::Zero(m, m);
        for (std::size_t c = 0; c < entries_.size(); ++c) {
            const double v = entries_[c].component->measurement_variance();
            if (v == 0.0) continue;
            for (Eigen::Index i = 0; i < m; ++i)
                for (Eigen::Index j = 0; j < m; ++j)
                    if (picks_[static_cast<std::size_t>(i)][c] &&
                        picks_[static_cast<std::size_t>(j)][c])
                        r(i, j) += v;
        }
        return r;
    }

    Vector initial_mean() const {
        Vector x = Vector::Zero(static_cast<Eigen::Index>(state_size_));
        for (const Entry& e : entries_)
            if (e.component->state_size() > 0)
                x.segment(static_cast<Eigen::Index>(e.offset),
                          static_cast<Eigen::Index>(e.component->state_size())) =
                    e.component->initial_mean();
        return x;
    }
    /// Block-diagonal P0; stationary components get their stationary covariance at period dt.
    Matrix initial_covariance(double dt) const {
        return initial_covariance(dt, default_initial_variance_);
    }
    /// The same with another variance for the non-stationary states that do not state one.
    Matrix initial_covariance(double dt, double default_variance) const {
        const auto n = static_cast<Eigen::Index>(state_size_);
        Matrix p = Matrix::Zero(n, n);
        for (const Entry& e : entries_) {
            const auto k = static_cast<Eigen::Index>(e.component->state_size());
            if (k == 0) continue;
            const auto o = static_cast<Eigen::Index>(e.offset);
            p.block(o, o, k, k) = e.component->initial_covariance(dt, default_variance);
        }
        return p;
    }
    /// P0 of non-stationary states when the component does not say (a "large" variance).
    double default_initial_variance() const { return default_initial_variance_; }
    void set_default_initial_variance(double v) {
        if (!(v >= 0.0) || !std::isfinite(v))
            throw ConfigError("the default initial variance must be a finite number >= 0", where_);
        default_initial_variance_ = v;
    }

    /// Throws ConfigError unless the model can run at period dt: at least one state, Q, R and P0
    /// positive semi-definite (each named in the message, at the offending component).
    void validate(double dt) const {
        if (!(dt > 0.0) || !std::isfinite(dt))
            throw ConfigError("the sample period must be a finite number > 0 (got " +
                                  std::to_string(dt) + ")",
                              where_);
        if (state_size_ == 0)
            throw ConfigError("the model has no state: add a signal or noise component with states "
                              "(white noise alone has none)",
                              where_);
        for (const Entry& e : entries_) {
            const auto k = static_cast<Eigen::Index>(e.component->state_size());
            const std::string who = "component '" + e.component->name() + "'";
            if (k > 0) {
                Matrix phi(k, k), q(k, k);
                e.component->transition(dt, phi, q);
                if (!phi.allFinite())
                    throw ConfigError("Phi of " + who + " is not finite", e.component->where());
                require_psd(q, "Q of " + who, e.component->where());
                require_psd(e.component->initial_covariance(dt, default_initial_variance_),
                            "P0 of " + who, e.component->where());
            }
        }
        require_psd(measurement_covariance(), "R (the sum of the white-noise components)", where_);
    }

    const SourceLocation& where() const { return where_; }
    void set_where(SourceLocation where) { where_ = std::move(where); }

private:
    struct Entry {
        std::unique_ptr<Component> component;
        Group group;
        std::size_t offset;
    };

    void rows_for(double t, MatrixRef h, const Group* only) const {
        h.setZero();
        for (std::size_t c = 0; c < entries_.size(); ++c) {
            const Entry& e = entries_[c];
            const auto n = static_cast<Eigen::Index>(e.component->state_size());
            if (n == 0 || (only && e.group != *only)) continue;
            for (std::size_t i = 0; i < picks_.size(); ++i)
                if (picks_[i][c])
                    e.component->output_row(t,
                                            h.row(static_cast<Eigen::Index>(i))
                                                .segment(static_cast<Eigen::Index>(e.offset), n));
        }
    }

    void rebuild_picks() {
        picks_.assign(measurement_size(), std::vector<bool>(entries_.size(), channels_.empty()));
        for (std::size_t i = 0; i < channels_.size(); ++i) {
            if (channels_[i].components.empty()) picks_[i].assign(entries_.size(), true);
            for (const auto& name : channels_[i].components)
                if (auto c = find_component(name)) picks_[i][*c] = true;
        }
    }

    std::vector<Entry> entries_;
    std::vector<Channel> channels_;
    std::vector<std::vector<bool>> picks_;
    std::size_t state_size_ = 0;
    double default_initial_variance_ = 1e6;
    SourceLocation where_;
};

} // namespace sensorflow::estimation
