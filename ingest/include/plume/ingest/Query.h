// SPDX-License-Identifier: MIT
// Finding the particle that went wrong: a small query language over one step's attributes
// (the second paper's "one bad particle among millions").
//
//   query   := ('top' | 'bottom') INT 'by' operand ['where' expr] | expr
//   expr    := and ('or' and)*            ('||' too)
//   and     := unary ('and' unary)*       ('&&' too)
//   unary   := 'not' unary | '(' expr ')' | test   ('!' too)
//   test    := 'nan' '(' operand ')' | 'inf' '(' operand ')' | 'nonfinite'
//            | operand OP number | number OP operand        OP: < <= > >= == !=
//   operand := 'x' | 'y' | 'z' | 'id' | 'speed' | NAME | NAME '[' INT ']' | NAME '.' (x|y|z)
//
// x, y, z are world positions and id the particle id (they shadow attributes of those names).
// NAME of a multi-component attribute without a component means its length; 'speed' is the
// attribute "speed" when the step has one, else the length of the first of "velocity", "vel",
// "v", "velocities", "u", "momentum" present. nan()/inf() of a multi-component attribute test
// every component; 'nonfinite' matches a NaN or Inf in any attribute or in the position.
// Comparisons with NaN are false (IEEE): nan(x) finds NaN values. `top k by a` ranks the
// finite values of a (ties by index), largest first; `bottom` smallest first.
//
// Particles with a NaN/Inf position are dropped at read (ParticleStep::droppedNonFinite), but
// the read keeps the first few of them (ParticleStep::dropped: raw double position, id, every
// attribute read): evaluateDropped() runs the same query over those rows, so `nonfinite`,
// `nan(x)` or `id == 42` still find them by id.
#pragma once
#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include "plume/Error.h"
#include "plume/ingest/ParticleStep.h"

namespace plume::ingest {

/// A query that does not parse or does not fit the step: what() names the position (1-based
/// column) and what was expected, e.g. "query 'speed >': at column 8: expected a number after '>'".
class QueryError : public plume::Error {
  public:
    QueryError(std::string message, std::size_t column)
        : plume::Error(std::move(message)), mColumn(column) {}
    std::size_t column() const noexcept { return mColumn; }  ///< 0 when not about a position

  private:
    std::size_t mColumn;
};

class Query {
  public:
    /// Parses `text`. Throws QueryError.
    static Query parse(std::string_view text);
    Query(Query&&) noexcept;
    Query& operator=(Query&&) noexcept;
    ~Query();

    const std::string& text() const noexcept { return mText; }
    /// Attribute names the query reads ('speed' lists the candidates it may use; x, y, z, id
    /// need none). Ask for exactly these, or all when needsAllAttributes().
    std::vector<std::string> attributes() const;
    /// 'nonfinite' looks at every attribute.
    bool needsAllAttributes() const noexcept;

    /// Indices of the matching particles of `step`, ascending (for top/bottom: in rank order).
    /// Throws QueryError when the step lacks an attribute the query names (listing those it has)
    /// or a component is out of range.
    std::vector<std::size_t> evaluate(const ParticleStep& step) const;
    /// The same over the rows dropped at read for a non-finite position (indices into
    /// step.dropped); top/bottom rank them apart.
    std::vector<std::size_t> evaluateDropped(const ParticleStep& step) const;

    struct Node;

  private:
    Query() = default;
    std::string mText;
    std::unique_ptr<Node> mRoot;
};

/// One byte per particle of `step`: 255 where the index is in `matches`, else 0 (the renderer's
/// highlight mask, uploaded like the colour attribute).
std::vector<std::uint8_t> highlightMask(std::size_t particleCount,
                                        const std::vector<std::size_t>& matches);

}  // namespace plume::ingest
