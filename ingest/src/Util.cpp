// SPDX-License-Identifier: MIT
#include "Util.h"

#include <algorithm>
#include <cctype>
#include <cstdio>

#include "plume/Hash.h"

namespace plume::ingest::util {

std::string lower(std::string_view s) {
    std::string out(s);
    for (char& c : out) c = static_cast<char>(std::tolower(static_cast<unsigned char>(c)));
    return out;
}

bool iequals(std::string_view a, std::string_view b) {
    return lower(a) == lower(b);
}

bool naturalLess(std::string_view a, std::string_view b) {
    auto digit = [](char c) { return std::isdigit(static_cast<unsigned char>(c)) != 0; };
    std::size_t i = 0, j = 0;
    while (i < a.size() && j < b.size()) {
        if (digit(a[i]) && digit(b[j])) {
            std::size_t ie = i, je = j;
            while (ie < a.size() && digit(a[ie])) ++ie;
            while (je < b.size() && digit(b[je])) ++je;
            // Compare numerically without overflow: strip leading zeros, then length, then text.
            std::size_t is = i, js = j;
            while (is + 1 < ie && a[is] == '0') ++is;
            while (js + 1 < je && b[js] == '0') ++js;
            const std::string_view na = a.substr(is, ie - is), nb = b.substr(js, je - js);
            if (na.size() != nb.size()) return na.size() < nb.size();
            if (na != nb) return na < nb;
            if (ie - i != je - j) return ie - i < je - j;  // "01" after "1"
            i = ie, j = je;
        } else {
            if (a[i] != b[j]) return a[i] < b[j];
            ++i, ++j;
        }
    }
    return a.size() - i < b.size() - j;
}

bool parseIndex(std::string_view digits, std::uint64_t& out) {
    if (digits.empty() || digits.size() > 19) return false;
    out = 0;
    for (char c : digits) {
        if (c < '0' || c > '9') return false;
        out = out * 10 + static_cast<std::uint64_t>(c - '0');
    }
    return true;
}

std::string shown(std::string_view text, std::size_t maxBytes) {
    std::string out;
    out.reserve(std::min(text.size(), maxBytes));
    auto escape = [&out](unsigned char c) {
        char buf[5];
        std::snprintf(buf, sizeof buf, "\\x%02X", c);
        out += buf;
    };
    std::size_t i = 0;
    while (i < text.size()) {
        if (out.size() >= maxBytes) {
            out += "...";
            break;
        }
        const auto c = static_cast<unsigned char>(text[i]);
        if (c < 0x20 || c == 0x7F) {
            escape(c);
            ++i;
            continue;
        }
        if (c < 0x80) {
            out += char(c);
            ++i;
            continue;
        }
        // A UTF-8 sequence: lead byte, 1-3 continuation bytes, no overlong forms or
        // surrogates (what nlohmann::json's dump checks).
        const std::size_t len = c >= 0xC2 && c <= 0xDF   ? 2
                                : c >= 0xE0 && c <= 0xEF ? 3
                                : c >= 0xF0 && c <= 0xF4 ? 4
                                                         : 0;
        bool ok = len > 0 && i + len <= text.size();
        for (std::size_t k = 1; ok && k < len; ++k)
            ok = (static_cast<unsigned char>(text[i + k]) & 0xC0) == 0x80;
        if (ok && len >= 3) {
            const auto c1 = static_cast<unsigned char>(text[i + 1]);
            ok = !(c == 0xE0 && c1 < 0xA0) && !(c == 0xED && c1 >= 0xA0) &&
                 !(c == 0xF0 && c1 < 0x90) && !(c == 0xF4 && c1 >= 0x90);
        }
        if (!ok) {
            escape(c);
            ++i;
            continue;
        }
        out.append(text.substr(i, len));
        i += len;
    }
    return out;
}

void WarningLog::add(const std::string& kind, std::string message) {
    auto [it, inserted] = mEntries.try_emplace(kind);
    if (inserted) {
        mOrder.push_back(kind);
        it->second.first = shown(message, kMaxMessageBytes);
    }
    ++it->second.count;
}

std::vector<std::string> WarningLog::lines() const {
    std::vector<std::string> out;
    for (const std::string& kind : mOrder) {
        const Entry& e = mEntries.at(kind);
        out.push_back(e.count > 1
                          ? e.first + " (and " + std::to_string(e.count - 1) + " more like it)"
                          : e.first);
    }
    return out;
}

void Fingerprint::add(std::string_view s) {
    mHash = fnv1a(s.data(), s.size(), mHash);
    const unsigned char separator = 0xff;  // so ("ab","c") != ("a","bc")
    mHash = fnv1a(&separator, 1, mHash);
}

std::string Fingerprint::hex() const {
    return hex16(mHash);
}

}  // namespace plume::ingest::util
