// SPDX-License-Identifier: MIT
// The query language (Query.h): comparisons, and/or/not, parentheses, nan/inf/nonfinite, top and
// bottom k, derived speed, components; bad queries give an error naming the column and what was
// expected; particles dropped at read for a NaN/Inf position are still found by id.
#include <gtest/gtest.h>

#include <cmath>
#include <limits>

#include "plume/ingest/Query.h"
#include "plume/ingest/Reader.h"

using namespace plume::ingest;

namespace {

constexpr double kNan = std::numeric_limits<double>::quiet_NaN();
constexpr float kNanF = std::numeric_limits<float>::quiet_NaN();
constexpr float kInfF = std::numeric_limits<float>::infinity();

/// Six rows; row 4 has a NaN x and is dropped at read. Ids 10..15, density, velocity (3).
ParticleStep sample() {
    StepAssembler a(0, 0.5, 6, "test.h5: step");
    const double x[6] = {-1, 0, 1, 2, kNan, 3}, y[6] = {0, 0, 0, 0, 0, 1e8},
                 z[6] = {0, 1, 2, 3, 4, 5};
    a.positions(0, x, y, z, 6);
    a.ids({10, 11, 12, 13, 14, 15});
    a.attribute("density", 1, {0.1f, 0.2f, kNanF, 0.05f, 0.3f, 0.2f});
    a.attribute("velocity", 3,
                {3, 4, 0,  // |v| 5
                 0, 0, 1,  // 1
                 1, 1, 1,  // 1.732
                 kInfF, 0, 0, 6, 8, 0, 0, 0, -2});
    return a.finish();
}

std::vector<std::size_t> run(const std::string& q, const ParticleStep& s) {
    return Query::parse(q).evaluate(s);
}

std::string errorOf(const std::string& q) {
    try {
        Query::parse(q);
    } catch (const QueryError& e) {
        return e.what();
    }
    return "(parsed)";
}

}  // namespace

TEST(Query, Comparisons) {
    const ParticleStep s = sample();
    ASSERT_EQ(s.count(), 5u);  // ids 10, 11, 12, 13, 15
    EXPECT_EQ(run("density <= 0.1", s), (std::vector<std::size_t>{0, 3}));
    EXPECT_EQ(run("id == 12", s), (std::vector<std::size_t>{2}));
    EXPECT_EQ(run("x < 0", s), (std::vector<std::size_t>{0}));
    EXPECT_EQ(run("0 > x", s), (std::vector<std::size_t>{0}));
    EXPECT_EQ(run("y >= 1e8", s), (std::vector<std::size_t>{4}));
    EXPECT_EQ(run("density != 0.2", s), (std::vector<std::size_t>{0, 2, 3}));  // NaN != x is true
    EXPECT_EQ(run("velocity[2] < -1", s), (std::vector<std::size_t>{4}));
    EXPECT_EQ(run("velocity.y == 4", s), (std::vector<std::size_t>{0}));
}

TEST(Query, LogicAndParentheses) {
    const ParticleStep s = sample();
    EXPECT_EQ(run("x > 0 and density > 0.1", s), (std::vector<std::size_t>{4}));
    EXPECT_EQ(run("x < 0 or id == 13", s), (std::vector<std::size_t>{0, 3}));
    EXPECT_EQ(run("not (x < 0 or id == 13)", s), (std::vector<std::size_t>{1, 2, 4}));
    EXPECT_EQ(run("!(x<0) && (id==11 || id==12)", s), (std::vector<std::size_t>{1, 2}));
    EXPECT_EQ(run("x > -5 and not x > 0 or z == 5", s), (std::vector<std::size_t>{0, 1, 4}));
}

TEST(Query, NonFiniteAndSpeed) {
    const ParticleStep s = sample();
    EXPECT_EQ(run("nan(density)", s), (std::vector<std::size_t>{2}));
    EXPECT_EQ(run("inf(velocity)", s), (std::vector<std::size_t>{3}));
    EXPECT_EQ(run("nonfinite", s), (std::vector<std::size_t>{2, 3}));
    EXPECT_EQ(run("speed > 4.9", s), (std::vector<std::size_t>{0, 3}));  // 5, inf
    EXPECT_EQ(run("velocity > 4.9", s), (std::vector<std::size_t>{0, 3}));
    const Query q = Query::parse("speed > 1 and x < 0");
    const auto names = q.attributes();
    EXPECT_NE(std::find(names.begin(), names.end(), "velocity"), names.end());
    EXPECT_FALSE(q.needsAllAttributes());
    EXPECT_TRUE(Query::parse("nonfinite").needsAllAttributes());
    EXPECT_TRUE(Query::parse("x < 0 and id > 3").attributes().empty());
}

TEST(Query, TopAndBottom) {
    const ParticleStep s = sample();
    // Ranks the finite values: speed 5, 1, 1.732, inf (skipped), 2.
    EXPECT_EQ(run("top 2 by speed", s), (std::vector<std::size_t>{0, 4}));
    EXPECT_EQ(run("bottom 1 by speed", s), (std::vector<std::size_t>{1}));
    EXPECT_EQ(run("top 10 by density", s), (std::vector<std::size_t>{1, 4, 0, 3}));  // tie by index
    EXPECT_EQ(run("top 1 by density where x > 1.5", s), (std::vector<std::size_t>{4}));
}

TEST(Query, DroppedRowsAreFoundById) {
    const ParticleStep s = sample();
    EXPECT_EQ(s.droppedNonFinite, 1u);
    ASSERT_EQ(s.dropped.count(), 1u);
    EXPECT_EQ(s.dropped.ids[0], 14);
    EXPECT_TRUE(std::isnan(s.dropped.positions[0]));
    ASSERT_EQ(s.dropped.attributes.size(), 2u);
    EXPECT_FLOAT_EQ(s.dropped.attributes[0].values[0], 0.3f);
    EXPECT_EQ(Query::parse("nonfinite").evaluateDropped(s), (std::vector<std::size_t>{0}));
    EXPECT_EQ(Query::parse("nan(x)").evaluateDropped(s), (std::vector<std::size_t>{0}));
    EXPECT_EQ(Query::parse("id == 14").evaluateDropped(s), (std::vector<std::size_t>{0}));
    EXPECT_TRUE(Query::parse("id == 14").evaluate(s).empty());
    EXPECT_TRUE(Query::parse("x < 0").evaluateDropped(s).empty());  // NaN < 0 is false
    EXPECT_EQ(Query::parse("speed > 9").evaluateDropped(s), (std::vector<std::size_t>{0}));
}

TEST(Query, EmptyStepAndHighlightMask) {
    StepAssembler a(0, 0, 0, "empty");
    a.attribute("density", 1, {});
    const ParticleStep s = a.finish();
    EXPECT_TRUE(run("density > 0", s).empty());
    EXPECT_TRUE(run("top 3 by density", s).empty());
    EXPECT_TRUE(Query::parse("nonfinite").evaluateDropped(s).empty());
    const auto mask = highlightMask(5, {1, 3, 99});
    EXPECT_EQ(mask, (std::vector<std::uint8_t>{0, 255, 0, 255, 0}));
}

TEST(Query, BadQueriesNameTheColumnAndWhatWasExpected) {
    EXPECT_EQ(errorOf("speed >"),
              "query 'speed >': at column 8: expected a number after '>', found the end");
    EXPECT_EQ(
        errorOf("speed 5"),
        "query 'speed 5': at column 7: expected a comparison (<, <=, >, >=, ==, !=), found '5'");
    EXPECT_EQ(errorOf("(x < 0"), "query '(x < 0': at column 7: expected ')', found the end");
    EXPECT_EQ(errorOf("x < 0)"), "query 'x < 0)': at column 6: unbalanced ')', found ')'");
    EXPECT_EQ(errorOf("x < 0 and"),
              "query 'x < 0 and': at column 10: expected an attribute name, 'not', '(' or a "
              "number, found the end");
    EXPECT_EQ(errorOf("top by speed"),
              "query 'top by speed': at column 5: expected a whole number of particles (>= 1), "
              "found 'by'");
    EXPECT_EQ(errorOf("top 3 speed"),
              "query 'top 3 speed': at column 7: expected 'by', found 'speed'");
    EXPECT_EQ(errorOf("x < 0 and top 3 by y"),
              "query 'x < 0 and top 3 by y': at column 11: 'top'/'bottom' only at the "
              "start of a query (top K by ATTR [where ...]), found 'top'");
    EXPECT_EQ(errorOf("x # 3"),
              "query 'x # 3': at column 3: expected an attribute, a number, a comparison, 'and', "
              "'or', 'not' or a parenthesis, found '#'");
    EXPECT_EQ(
        errorOf("x[1] > 0"),
        "query 'x[1] > 0': at column 1: expected no component: 'x' is a single value, found 'x'");
    EXPECT_EQ(
        errorOf(""),
        "query '': at column 1: expected an attribute name, 'not', '(' or a number, found the end");
    EXPECT_EQ(errorOf("nan(x"), "query 'nan(x': at column 6: expected ')', found the end");
    // Attributes the step lacks: named, with the list of those it has.
    const ParticleStep s = sample();
    try {
        run("pressure > 1", s);
        FAIL();
    } catch (const QueryError& e) {
        EXPECT_EQ(std::string(e.what()),
                  "query 'pressure > 1': at column 1: no attribute 'pressure' in this step; it "
                  "has: density, velocity (and x, y, z, id)");
        EXPECT_EQ(e.column(), 1u);
    }
    EXPECT_THROW(run("velocity[3] > 0", s), QueryError);
    EXPECT_EQ(run("\"density\" > 0.25", s), (std::vector<std::size_t>{}));
}
