// SPDX-License-Identifier: MIT
#include "plume/cache/PlayOrder.h"

namespace plume::cache {

std::optional<std::size_t> PlayOrder::next(std::size_t step, int& direction) const noexcept {
    if (first == last) {
        if (loop || pingPong) return first;
        return std::nullopt;
    }
    if (direction >= 0) {
        if (step < last) return step + 1;
        if (pingPong) {
            direction = -1;
            return last - 1;
        }
        if (loop) return first;
        return std::nullopt;
    }
    if (step > first) return step - 1;
    if (pingPong) {
        direction = +1;
        return first + 1;
    }
    if (loop) return last;
    return std::nullopt;
}

std::size_t PlayOrder::distance(std::size_t p, int direction, std::size_t s) const noexcept {
    if (!contains(p) || !contains(s)) return kNever;
    if (direction >= 0) {
        if (s >= p) return s - p;
        if (pingPong) return (last - p) + (last - s);  // after the bounce at `last`
        if (loop) return size() - (p - s);             // after the wrap to `first`
        return kNever;
    }
    if (s <= p) return p - s;
    if (pingPong) return (p - first) + (s - first);
    if (loop) return size() - (s - p);
    return kNever;
}

}  // namespace plume::cache
