// SPDX-License-Identifier: MIT
// The query language of Query.h: a tokenizer, a recursive-descent parser into a small tree,
// and a column-at-a-time evaluator (each node gives a value column or a mask over all rows).
#include "plume/ingest/Query.h"

#include <algorithm>
#include <cctype>
#include <cmath>
#include <cstdlib>
#include <numeric>

namespace plume::ingest {

namespace {

const char* const kSpeedSources[] = {"velocity", "vel", "v", "velocities", "u", "momentum"};

enum class Tok { Ident, Number, Op, LParen, RParen, LBracket, RBracket, Dot, And, Or, Not, End };

struct Token {
    Tok kind = Tok::End;
    std::string text;
    double number = 0;
    std::size_t column = 0;  // 1-based
};

enum class Cmp { Lt, Le, Gt, Ge, Eq, Ne };

Cmp flip(Cmp c) {
    switch (c) {
        case Cmp::Lt:
            return Cmp::Gt;
        case Cmp::Le:
            return Cmp::Ge;
        case Cmp::Gt:
            return Cmp::Lt;
        case Cmp::Ge:
            return Cmp::Le;
        default:
            return c;
    }
}

bool identStart(char c) {
    return std::isalpha(static_cast<unsigned char>(c)) || c == '_';
}
bool identChar(char c) {
    return std::isalnum(static_cast<unsigned char>(c)) || c == '_' || c == '/' || c == ':';
}

}  // namespace

struct Operand {
    enum Kind { X, Y, Z, Id, Speed, Attr } kind = Attr;
    std::string name;
    int component = -1;  // -1: the value (length of a vector)
    std::size_t column = 0;
};

struct Query::Node {
    enum Type { Or, And, Not, Compare, IsNan, IsInf, NonFinite, Rank } type = Compare;
    std::vector<std::unique_ptr<Node>> kids;  // Or/And/Not; Rank: the optional filter
    Operand operand;
    Cmp cmp = Cmp::Lt;
    double value = 0;
    std::size_t k = 0;
    bool top = true;
};

namespace {

using Node = Query::Node;

class Parser {
  public:
    explicit Parser(std::string_view text) : mText(text) { tokenize(); }

    std::unique_ptr<Node> parseQuery() {
        std::unique_ptr<Node> root;
        if (peekWord("top") || peekWord("bottom")) {
            root = std::make_unique<Node>();
            root->type = Node::Rank;
            root->top = next().text == "top";
            const Token& k = peek();
            if (k.kind != Tok::Number || k.number < 1 || k.number != std::floor(k.number) ||
                k.number > 1e9)
                fail(k, "expected a whole number of particles (>= 1)");
            root->k = std::size_t(next().number);
            if (!peekWord("by")) fail(peek(), "expected 'by'");
            next();
            root->operand = parseOperand();
            if (peekWord("where")) {
                next();
                root->kids.push_back(parseOr());
            }
        } else {
            root = parseOr();
        }
        if (peek().kind != Tok::End)
            fail(peek(),
                 peek().kind == Tok::RParen ? "unbalanced ')'" : "expected 'and', 'or' or the end");
        return root;
    }

  private:
    [[noreturn]] void fail(const Token& at, const std::string& what) const {
        const std::string found = at.kind == Tok::End ? "the end" : "'" + at.text + "'";
        throw QueryError("query '" + std::string(mText) + "': at column " +
                             std::to_string(at.column) + ": " + what + ", found " + found,
                         at.column);
    }

    void tokenize() {
        std::size_t i = 0;
        const std::size_t n = mText.size();
        while (true) {
            while (i < n && std::isspace(static_cast<unsigned char>(mText[i]))) ++i;
            Token t;
            t.column = i + 1;
            if (i >= n) {
                mTokens.push_back(t);
                return;
            }
            const char c = mText[i];
            auto two = [&](const char* s) {
                return i + 1 < n && mText[i] == s[0] && mText[i + 1] == s[1];
            };
            if (std::isdigit(static_cast<unsigned char>(c)) ||
                ((c == '.' || c == '-' || c == '+') && i + 1 < n &&
                 (std::isdigit(static_cast<unsigned char>(mText[i + 1])) || mText[i + 1] == '.'))) {
                const std::string rest(mText.substr(i));
                char* end = nullptr;
                t.number = std::strtod(rest.c_str(), &end);
                const std::size_t len = std::size_t(end - rest.c_str());
                if (len == 0) {
                    t.kind = Tok::Op, t.text = std::string(1, c);
                    fail(t, "expected a number");
                }
                t.kind = Tok::Number;
                t.text = rest.substr(0, len);
                i += len;
            } else if (identStart(c)) {
                std::size_t j = i;
                while (j < n && identChar(mText[j])) ++j;
                t.text = std::string(mText.substr(i, j - i));
                t.kind = t.text == "and"   ? Tok::And
                         : t.text == "or"  ? Tok::Or
                         : t.text == "not" ? Tok::Not
                                           : Tok::Ident;
                i = j;
            } else if (c == '"' || c == '`') {
                const std::size_t j = mText.find(c, i + 1);
                if (j == std::string_view::npos) {
                    t.kind = Tok::Op, t.text = std::string(1, c);
                    fail(t, std::string("expected a closing ") + c);
                }
                t.kind = Tok::Ident;
                t.text = std::string(mText.substr(i + 1, j - i - 1));
                mQuoted.push_back(mTokens.size());
                i = j + 1;
            } else if (two("<=") || two(">=") || two("==") || two("!=")) {
                t.kind = Tok::Op, t.text = std::string(mText.substr(i, 2)), i += 2;
            } else if (two("&&")) {
                t.kind = Tok::And, t.text = "&&", i += 2;
            } else if (two("||")) {
                t.kind = Tok::Or, t.text = "||", i += 2;
            } else if (c == '<' || c == '>' || c == '=') {
                t.kind = Tok::Op, t.text = std::string(1, c), ++i;
            } else if (c == '!') {
                t.kind = Tok::Not, t.text = "!", ++i;
            } else if (c == '(' || c == ')' || c == '[' || c == ']' || c == '.') {
                t.kind = c == '('   ? Tok::LParen
                         : c == ')' ? Tok::RParen
                         : c == '[' ? Tok::LBracket
                         : c == ']' ? Tok::RBracket
                                    : Tok::Dot;
                t.text = std::string(1, c), ++i;
            } else {
                t.kind = Tok::Op, t.text = std::string(1, c);
                fail(t,
                     "expected an attribute, a number, a comparison, 'and', 'or', 'not' or a "
                     "parenthesis");
            }
            mTokens.push_back(std::move(t));
        }
    }

    const Token& peek() const { return mTokens[mPos]; }
    Token next() { return mTokens[mPos < mTokens.size() - 1 ? mPos++ : mPos]; }
    bool quoted(std::size_t pos) const {
        return std::find(mQuoted.begin(), mQuoted.end(), pos) != mQuoted.end();
    }
    bool peekWord(const char* w) const {
        return peek().kind == Tok::Ident && peek().text == w && !quoted(mPos);
    }

    std::unique_ptr<Node> parseOr() {
        auto left = parseAnd();
        while (peek().kind == Tok::Or) {
            next();
            auto n = std::make_unique<Node>();
            n->type = Node::Or;
            n->kids.push_back(std::move(left));
            n->kids.push_back(parseAnd());
            left = std::move(n);
        }
        return left;
    }

    std::unique_ptr<Node> parseAnd() {
        auto left = parseUnary();
        while (peek().kind == Tok::And) {
            next();
            auto n = std::make_unique<Node>();
            n->type = Node::And;
            n->kids.push_back(std::move(left));
            n->kids.push_back(parseUnary());
            left = std::move(n);
        }
        return left;
    }

    std::unique_ptr<Node> parseUnary() {
        if (peek().kind == Tok::Not) {
            next();
            auto n = std::make_unique<Node>();
            n->type = Node::Not;
            n->kids.push_back(parseUnary());
            return n;
        }
        if (peek().kind == Tok::LParen) {
            next();
            auto inner = parseOr();
            if (peek().kind != Tok::RParen) fail(peek(), "expected ')'");
            next();
            return inner;
        }
        if (peekWord("top") || peekWord("bottom"))
            fail(peek(), "'top'/'bottom' only at the start of a query (top K by ATTR [where ...])");
        if (peekWord("nonfinite")) {
            next();
            auto n = std::make_unique<Node>();
            n->type = Node::NonFinite;
            return n;
        }
        if ((peekWord("nan") || peekWord("inf")) && mTokens[mPos + 1].kind == Tok::LParen) {
            auto n = std::make_unique<Node>();
            n->type = next().text == "nan" ? Node::IsNan : Node::IsInf;
            next();
            n->operand = parseOperand();
            if (peek().kind != Tok::RParen) fail(peek(), "expected ')'");
            next();
            return n;
        }
        auto n = std::make_unique<Node>();
        n->type = Node::Compare;
        if (peek().kind == Tok::Number) {  // 5 < speed
            n->value = next().number;
            n->cmp = flip(parseCmp());
            n->operand = parseOperand();
            return n;
        }
        if (peek().kind != Tok::Ident)
            fail(peek(), "expected an attribute name, 'not', '(' or a number");
        n->operand = parseOperand();
        n->cmp = parseCmp();
        if (peek().kind != Tok::Number)
            fail(peek(), "expected a number after '" + mTokens[mPos - 1].text + "'");
        n->value = next().number;
        return n;
    }

    Cmp parseCmp() {
        const Token& t = peek();
        if (t.kind != Tok::Op) fail(t, "expected a comparison (<, <=, >, >=, ==, !=)");
        next();
        if (t.text == "<") return Cmp::Lt;
        if (t.text == "<=") return Cmp::Le;
        if (t.text == ">") return Cmp::Gt;
        if (t.text == ">=") return Cmp::Ge;
        if (t.text == "!=") return Cmp::Ne;
        return Cmp::Eq;  // "==" or "="
    }

    Operand parseOperand() {
        const Token& t = peek();
        if (t.kind != Tok::Ident) fail(t, "expected an attribute name");
        const bool q = quoted(mPos);
        Operand o;
        o.column = t.column;
        o.name = next().text;
        if (!q) {
            if (o.name == "x")
                o.kind = Operand::X;
            else if (o.name == "y")
                o.kind = Operand::Y;
            else if (o.name == "z")
                o.kind = Operand::Z;
            else if (o.name == "id")
                o.kind = Operand::Id;
            else if (o.name == "speed")
                o.kind = Operand::Speed;
        }
        if (peek().kind == Tok::LBracket) {
            next();
            const Token& c = peek();
            if (c.kind != Tok::Number || c.number < 0 || c.number != std::floor(c.number) ||
                c.number > 64)
                fail(c, "expected a component index (0, 1, 2, ...)");
            o.component = int(next().number);
            if (peek().kind != Tok::RBracket) fail(peek(), "expected ']'");
            next();
        } else if (peek().kind == Tok::Dot) {
            next();
            const Token& c = peek();
            if (c.kind != Tok::Ident || (c.text != "x" && c.text != "y" && c.text != "z"))
                fail(c, "expected x, y or z after '.'");
            o.component = c.text[0] - 'x';
            next();
        }
        if (o.component >= 0 && o.kind != Operand::Attr) {
            if (o.kind == Operand::Speed) {
                o.kind = Operand::Attr;  // speed[0]: the attribute "speed" itself
            } else {
                Token at;
                at.kind = Tok::Ident, at.column = o.column, at.text = o.name;
                fail(at, "expected no component: '" + o.name + "' is a single value");
            }
        }
        return o;
    }

    std::string_view mText;
    std::vector<Token> mTokens;
    std::vector<std::size_t> mQuoted;
    std::size_t mPos = 0;
};

/// The rows a query runs over: the kept particles or the dropped ones.
struct Rows {
    std::size_t n = 0;
    const std::vector<std::int64_t>* ids = nullptr;
    const std::vector<AttributeData>* attributes = nullptr;
    const float* offsets = nullptr;  // with origin (kept rows)
    glm::dvec3 origin{0.0};
    const double* raw = nullptr;  // dropped rows

    double position(std::size_t i, int axis) const {
        return raw ? raw[3 * i + std::size_t(axis)]
                   : origin[axis] + double(offsets[3 * i + std::size_t(axis)]);
    }
    const AttributeData* attribute(const std::string& name) const {
        for (const auto& a : *attributes)
            if (a.name == name) return &a;
        return nullptr;
    }
};

[[noreturn]] void failAt(const std::string& text, const Operand& o, const std::string& what) {
    throw QueryError("query '" + text + "': at column " + std::to_string(o.column) + ": " + what,
                     o.column);
}

std::string namesOf(const Rows& rows) {
    std::string s;
    for (const auto& a : *rows.attributes) s += (s.empty() ? "" : ", ") + a.name;
    return s.empty() ? "(none)" : s;
}

const AttributeData& resolve(const std::string& text, const Operand& o, const Rows& rows) {
    if (o.kind == Operand::Speed) {
        if (const auto* a = rows.attribute("speed")) return *a;
        for (const char* name : kSpeedSources)
            if (const auto* a = rows.attribute(name)) return *a;
        failAt(text, o,
               "'speed' needs an attribute 'speed' or a velocity (velocity, vel, v, velocities, u, "
               "momentum); this step has: " +
                   namesOf(rows));
    }
    const auto* a = rows.attribute(o.name);
    if (!a)
        failAt(text, o,
               "no attribute '" + o.name + "' in this step; it has: " + namesOf(rows) +
                   " (and x, y, z, id)");
    if (o.component >= a->components)
        failAt(text, o,
               "'" + o.name + "' has " + std::to_string(a->components) + " component(s), no [" +
                   std::to_string(o.component) + "]");
    return *a;
}

std::vector<double> column(const std::string& text, const Operand& o, const Rows& rows) {
    std::vector<double> v(rows.n);
    switch (o.kind) {
        case Operand::X:
        case Operand::Y:
        case Operand::Z:
            for (std::size_t i = 0; i < rows.n; ++i) v[i] = rows.position(i, int(o.kind));
            return v;
        case Operand::Id:
            for (std::size_t i = 0; i < rows.n; ++i) v[i] = double((*rows.ids)[i]);
            return v;
        default:
            break;
    }
    const AttributeData& a = resolve(text, o, rows);
    const std::size_t w = std::size_t(a.components);
    if (o.component >= 0 || w == 1) {
        const std::size_t c = std::size_t(std::max(o.component, 0));
        for (std::size_t i = 0; i < rows.n; ++i) v[i] = a.values[i * w + c];
    } else {
        for (std::size_t i = 0; i < rows.n; ++i) {
            double s = 0;
            for (std::size_t c = 0; c < w; ++c)
                s += double(a.values[i * w + c]) * a.values[i * w + c];
            v[i] = std::sqrt(s);
        }
    }
    return v;
}

using Mask = std::vector<std::uint8_t>;

/// Rows where any value of `o` (every component of a vector) satisfies `test`.
template <class Test>
Mask anyValue(const std::string& text, const Operand& o, const Rows& rows, Test test) {
    Mask m(rows.n, 0);
    if (o.kind != Operand::Attr && o.kind != Operand::Speed) {
        const auto v = column(text, o, rows);
        for (std::size_t i = 0; i < rows.n; ++i) m[i] = test(v[i]);
        return m;
    }
    const AttributeData& a = resolve(text, o, rows);
    const std::size_t w = std::size_t(a.components);
    for (std::size_t i = 0; i < rows.n; ++i)
        for (std::size_t c = 0; c < w; ++c)
            if ((o.component < 0 || std::size_t(o.component) == c) &&
                test(double(a.values[i * w + c])))
                m[i] = 1;
    return m;
}

Mask evalMask(const std::string& text, const Node& n, const Rows& rows) {
    switch (n.type) {
        case Node::Or:
        case Node::And: {
            Mask a = evalMask(text, *n.kids[0], rows);
            const Mask b = evalMask(text, *n.kids[1], rows);
            for (std::size_t i = 0; i < rows.n; ++i)
                a[i] = n.type == Node::Or ? (a[i] | b[i]) : (a[i] & b[i]);
            return a;
        }
        case Node::Not: {
            Mask a = evalMask(text, *n.kids[0], rows);
            for (auto& v : a) v = !v;
            return a;
        }
        case Node::IsNan:
            return anyValue(text, n.operand, rows, [](double v) { return std::isnan(v); });
        case Node::IsInf:
            return anyValue(text, n.operand, rows, [](double v) { return std::isinf(v); });
        case Node::NonFinite: {
            Mask m(rows.n, 0);
            for (std::size_t i = 0; i < rows.n; ++i)
                for (int a = 0; a < 3; ++a)
                    if (!std::isfinite(rows.position(i, a))) m[i] = 1;
            for (const auto& a : *rows.attributes) {
                const std::size_t w = std::size_t(a.components);
                for (std::size_t i = 0; i < rows.n; ++i)
                    for (std::size_t c = 0; c < w; ++c)
                        if (!std::isfinite(a.values[i * w + c])) m[i] = 1;
            }
            return m;
        }
        case Node::Compare: {
            const auto v = column(text, n.operand, rows);
            Mask m(rows.n, 0);
            // Attributes are stored as float: compare them with the literal rounded to float,
            // so that `density == 0.2` finds the 0.2f the file holds. Positions and ids: double.
            const bool single = n.operand.kind == Operand::Attr || n.operand.kind == Operand::Speed;
            const double x = single ? double(float(n.value)) : n.value;
            for (std::size_t i = 0; i < rows.n; ++i) {
                const double a = single ? double(float(v[i])) : v[i];
                switch (n.cmp) {
                    case Cmp::Lt:
                        m[i] = a < x;
                        break;
                    case Cmp::Le:
                        m[i] = a <= x;
                        break;
                    case Cmp::Gt:
                        m[i] = a > x;
                        break;
                    case Cmp::Ge:
                        m[i] = a >= x;
                        break;
                    case Cmp::Eq:
                        m[i] = a == x;
                        break;
                    case Cmp::Ne:
                        m[i] = a != x;
                        break;
                }
            }
            return m;
        }
        case Node::Rank:
            break;
    }
    return Mask(rows.n, 0);
}

std::vector<std::size_t> evaluateRows(const std::string& text, const Node& root, const Rows& rows) {
    std::vector<std::size_t> out;
    if (root.type != Node::Rank) {
        const Mask m = evalMask(text, root, rows);
        for (std::size_t i = 0; i < rows.n; ++i)
            if (m[i]) out.push_back(i);
        return out;
    }
    const auto v = column(text, root.operand, rows);
    const Mask filter = root.kids.empty() ? Mask(rows.n, 1) : evalMask(text, *root.kids[0], rows);
    for (std::size_t i = 0; i < rows.n; ++i)
        if (filter[i] && std::isfinite(v[i])) out.push_back(i);
    const std::size_t k = std::min(root.k, out.size());
    auto before = [&](std::size_t a, std::size_t b) {
        if (v[a] != v[b]) return root.top ? v[a] > v[b] : v[a] < v[b];
        return a < b;
    };
    std::partial_sort(out.begin(), out.begin() + std::ptrdiff_t(k), out.end(), before);
    out.resize(k);
    return out;
}

void collect(const Node& n, std::vector<std::string>& names, bool& all) {
    if (n.type == Node::NonFinite) all = true;
    if (n.type == Node::Compare || n.type == Node::IsNan || n.type == Node::IsInf ||
        n.type == Node::Rank) {
        if (n.operand.kind == Operand::Attr) names.push_back(n.operand.name);
        if (n.operand.kind == Operand::Speed) {
            names.push_back("speed");
            for (const char* s : kSpeedSources) names.push_back(s);
        }
    }
    for (const auto& k : n.kids) collect(*k, names, all);
}

}  // namespace

Query Query::parse(std::string_view text) {
    Query q;
    q.mText = std::string(text);
    Parser p(q.mText);
    q.mRoot = p.parseQuery();
    return q;
}

Query::Query(Query&&) noexcept = default;
Query& Query::operator=(Query&&) noexcept = default;
Query::~Query() = default;

std::vector<std::string> Query::attributes() const {
    std::vector<std::string> names;
    bool all = false;
    collect(*mRoot, names, all);
    std::vector<std::string> unique;
    for (auto& n : names)
        if (std::find(unique.begin(), unique.end(), n) == unique.end())
            unique.push_back(std::move(n));
    return unique;
}

bool Query::needsAllAttributes() const noexcept {
    std::vector<std::string> names;
    bool all = false;
    collect(*mRoot, names, all);
    return all;
}

std::vector<std::size_t> Query::evaluate(const ParticleStep& step) const {
    Rows rows;
    rows.n = step.count();
    rows.ids = &step.ids;
    rows.attributes = &step.attributes;
    rows.offsets = step.offsets.data();
    rows.origin = step.origin;
    return evaluateRows(mText, *mRoot, rows);
}

std::vector<std::size_t> Query::evaluateDropped(const ParticleStep& step) const {
    Rows rows;
    rows.n = step.dropped.count();
    if (rows.n == 0) return {};
    rows.ids = &step.dropped.ids;
    rows.attributes = &step.dropped.attributes;
    rows.raw = step.dropped.positions.data();
    return evaluateRows(mText, *mRoot, rows);
}

std::vector<std::uint8_t> highlightMask(std::size_t particleCount,
                                        const std::vector<std::size_t>& matches) {
    std::vector<std::uint8_t> m(particleCount, 0);
    for (const std::size_t i : matches)
        if (i < particleCount) m[i] = 255;
    return m;
}

}  // namespace plume::ingest
