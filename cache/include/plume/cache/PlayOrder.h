// SPDX-License-Identifier: MIT
// The order in which playback visits steps (forward, backward, looping, ping-pong): what the
// streaming cache prefetches along and evicts against, and what a player steps through.
#pragma once
#include <cstddef>
#include <limits>
#include <optional>

namespace plume::cache {

struct PlayOrder {
    static constexpr std::size_t kNever = std::numeric_limits<std::size_t>::max();

    std::size_t first = 0, last = 0;  ///< the range played, both included
    bool loop = false;  ///< after the last step comes the first again (in the playing direction)
    bool pingPong = false;  ///< at either end the direction reverses (repeats for ever)

    std::size_t size() const noexcept { return last - first + 1; }
    bool contains(std::size_t s) const noexcept { return s >= first && s <= last; }

    /// The step after `step` when playing in `direction` (+1 or -1), nullopt at the end of a
    /// sequence that neither loops nor bounces. At a ping-pong end `direction` is reversed.
    std::optional<std::size_t> next(std::size_t step, int& direction) const noexcept;

    /// How many steps after playhead `p` (playing in `direction`) step `s` is first shown:
    /// 0 for `p` itself, kNever for a step the playhead will not reach (behind it, without
    /// loop or ping-pong, or outside the range).
    std::size_t distance(std::size_t p, int direction, std::size_t s) const noexcept;
};

}  // namespace plume::cache
