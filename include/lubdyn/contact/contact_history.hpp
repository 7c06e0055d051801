/// \file
/// \brief Per-contact state keyed by the pair's identity, so it survives neighbour-list
/// rebuilds.
#pragma once

#include <lubdyn/neighbors/pair.hpp>

#include <algorithm>
#include <cstdint>
#include <vector>

namespace lubdyn {

/// \brief Contacts with their states, sorted by pair key. Written only by the integrator,
/// after a step is accepted; everything that measures reads it.
template <class State>
class ContactHistory {
public:
    struct Entry {
        Pair pair;
        State state;
    };

    /// \brief The state of a pair in contact, or nullptr if it is not in contact.
    const State* find(const Pair& p) const {
        auto it = std::lower_bound(entries_.begin(), entries_.end(), p.key(),
                                   [](const Entry& e, std::uint64_t k) { return e.pair.key() < k; });
        return it != entries_.end() && it->pair == p ? &it->state : nullptr;
    }

    /// \brief Appends a contact; keys must come in increasing order.
    void push_back(const Pair& p, const State& s) { entries_.push_back({p, s}); }
    void clear() { entries_.clear(); }
    std::size_t size() const { return entries_.size(); }
    const std::vector<Entry>& entries() const { return entries_; }

private:
    std::vector<Entry> entries_;
};

}  // namespace lubdyn
