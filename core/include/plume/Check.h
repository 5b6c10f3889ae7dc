// SPDX-License-Identifier: MIT
// Two levels of assert, for invariants of the code (never for bad input: that is a plume::Error
// with a message for the user). After pbrt-v4's util/check.h.
//
//   PLUME_CHECK(cond), PLUME_CHECK_EQ/NE/LT/LE/GT/GE(a, b)   always on, in every build
//   PLUME_DCHECK(cond), PLUME_DCHECK_EQ/NE/LT/LE/GT/GE(a, b) on in debug builds (no NDEBUG, or
//       PLUME_DCHECK_IS_ON=1); otherwise compiled out: the operands are not evaluated
//
// A failed check throws plume::CheckFailure, whose message names the expression, both values
// and where: "check failed: v.size() == 3 * n (7 vs 9) at cache/src/Arrows.cpp:34". It throws
// rather than aborts so that the one catch in `plume`'s main prints it as an internal error
// (exit 70) and the viewer's and the streaming cache's error paths show it instead of dying;
// in a noexcept function it ends the process through std::terminate, which prints it too.
// CheckFailure is a std::logic_error, not a plume::Error: code that recovers from bad input
// (catch (const plume::Error&)) does not swallow a bug as if it were a damaged file.
//
// Integers are compared as numbers (std::cmp_less and friends): PLUME_CHECK_LT(-1, v.size())
// holds, and mixing signed and unsigned operands needs no cast. Values print as numbers,
// strings or addresses; other types print "(not printable)".
#pragma once
#include <stdexcept>
#include <string>
#include <string_view>
#include <type_traits>
#include <utility>

namespace plume {

/// Thrown by a failed PLUME_CHECK / PLUME_DCHECK: a bug in Plume, not a problem of the input.
class CheckFailure : public std::logic_error {
  public:
    using std::logic_error::logic_error;
};

namespace detail {

[[noreturn]] void checkFailed(const char* expression, const char* file, int line);
[[noreturn]] void checkFailed(const char* expression, const std::string& a, const std::string& b,
                              const char* file, int line);

std::string checkValue(long long v);
std::string checkValue(unsigned long long v);
std::string checkValue(double v);
std::string checkFloat(float v);
std::string checkBool(bool v);
std::string checkAddress(const void* p);
std::string checkString(std::string_view s);

template <class T>
inline constexpr bool kCheckCharType =
    std::is_same_v<T, char> || std::is_same_v<T, signed char> || std::is_same_v<T, unsigned char> ||
    std::is_same_v<T, wchar_t> || std::is_same_v<T, char8_t> || std::is_same_v<T, char16_t> ||
    std::is_same_v<T, char32_t>;

/// What std::cmp_equal and friends accept: integers that are not bool or a character type.
template <class T>
inline constexpr bool kCheckInteger =
    std::is_integral_v<T> && !std::is_same_v<T, bool> && !kCheckCharType<T>;

template <class T>
std::string checkText(const T& v) {
    if constexpr (std::is_same_v<T, bool>) {
        return checkBool(v);
    } else if constexpr (std::is_enum_v<T>) {
        return checkValue(static_cast<long long>(v));
    } else if constexpr (std::is_integral_v<T> && std::is_signed_v<T>) {
        return checkValue(static_cast<long long>(v));
    } else if constexpr (std::is_integral_v<T>) {
        return checkValue(static_cast<unsigned long long>(v));
    } else if constexpr (std::is_same_v<T, float>) {
        return checkFloat(v);
    } else if constexpr (std::is_floating_point_v<T>) {
        return checkValue(static_cast<double>(v));
    } else if constexpr (std::is_null_pointer_v<T>) {
        return "nullptr";
    } else if constexpr (std::is_pointer_v<T> &&
                         kCheckCharType<std::remove_cv_t<std::remove_pointer_t<T>>>) {
        return v ? checkString(reinterpret_cast<const char*>(v)) : std::string("nullptr");
    } else if constexpr (std::is_pointer_v<T>) {
        return checkAddress(reinterpret_cast<const void*>(v));
    } else if constexpr (std::is_convertible_v<const T&, std::string_view>) {
        return checkString(std::string_view(v));
    } else {
        return "(not printable)";
    }
}

// The comparisons, integers as numbers whatever their signedness.
#define PLUME_CHECK_COMPARISON_(name, op, cmp)              \
    template <class A, class B>                             \
    constexpr bool name(const A& a, const B& b) {           \
        if constexpr (kCheckInteger<A> && kCheckInteger<B>) \
            return cmp(a, b);                               \
        else                                                \
            return a op b;                                  \
    }
PLUME_CHECK_COMPARISON_(checkEq, ==, std::cmp_equal)
PLUME_CHECK_COMPARISON_(checkNe, !=, std::cmp_not_equal)
PLUME_CHECK_COMPARISON_(checkLt, <, std::cmp_less)
PLUME_CHECK_COMPARISON_(checkLe, <=, std::cmp_less_equal)
PLUME_CHECK_COMPARISON_(checkGt, >, std::cmp_greater)
PLUME_CHECK_COMPARISON_(checkGe, >=, std::cmp_greater_equal)
#undef PLUME_CHECK_COMPARISON_

}  // namespace detail
}  // namespace plume

#define PLUME_CHECK(cond)                                            \
    do {                                                             \
        if (!(cond)) [[unlikely]]                                    \
            ::plume::detail::checkFailed(#cond, __FILE__, __LINE__); \
    } while (false)

#define PLUME_CHECK_OP_(compare, op, a, b)                                      \
    do {                                                                        \
        const auto& plumeCheckA_ = (a);                                         \
        const auto& plumeCheckB_ = (b);                                         \
        if (!::plume::detail::compare(plumeCheckA_, plumeCheckB_)) [[unlikely]] \
            ::plume::detail::checkFailed(                                       \
                #a " " #op " " #b, ::plume::detail::checkText(plumeCheckA_),    \
                ::plume::detail::checkText(plumeCheckB_), __FILE__, __LINE__);  \
    } while (false)

#define PLUME_CHECK_EQ(a, b) PLUME_CHECK_OP_(checkEq, ==, a, b)
#define PLUME_CHECK_NE(a, b) PLUME_CHECK_OP_(checkNe, !=, a, b)
#define PLUME_CHECK_LT(a, b) PLUME_CHECK_OP_(checkLt, <, a, b)
#define PLUME_CHECK_LE(a, b) PLUME_CHECK_OP_(checkLe, <=, a, b)
#define PLUME_CHECK_GT(a, b) PLUME_CHECK_OP_(checkGt, >, a, b)
#define PLUME_CHECK_GE(a, b) PLUME_CHECK_OP_(checkGe, >=, a, b)

#ifndef PLUME_DCHECK_IS_ON
#ifdef NDEBUG
#define PLUME_DCHECK_IS_ON 0
#else
#define PLUME_DCHECK_IS_ON 1
#endif
#endif

#if PLUME_DCHECK_IS_ON
#define PLUME_DCHECK(cond) PLUME_CHECK(cond)
#define PLUME_DCHECK_EQ(a, b) PLUME_CHECK_EQ(a, b)
#define PLUME_DCHECK_NE(a, b) PLUME_CHECK_NE(a, b)
#define PLUME_DCHECK_LT(a, b) PLUME_CHECK_LT(a, b)
#define PLUME_DCHECK_LE(a, b) PLUME_CHECK_LE(a, b)
#define PLUME_DCHECK_GT(a, b) PLUME_CHECK_GT(a, b)
#define PLUME_DCHECK_GE(a, b) PLUME_CHECK_GE(a, b)
#else
// Still compiled (a typo is an error in every build), never evaluated.
#define PLUME_DCHECK(cond)     \
    do {                       \
        (void)sizeof(!(cond)); \
    } while (false)
#define PLUME_DCHECK_OP_(compare, a, b)                   \
    do {                                                  \
        (void)sizeof(::plume::detail::compare((a), (b))); \
    } while (false)
#define PLUME_DCHECK_EQ(a, b) PLUME_DCHECK_OP_(checkEq, a, b)
#define PLUME_DCHECK_NE(a, b) PLUME_DCHECK_OP_(checkNe, a, b)
#define PLUME_DCHECK_LT(a, b) PLUME_DCHECK_OP_(checkLt, a, b)
#define PLUME_DCHECK_LE(a, b) PLUME_DCHECK_OP_(checkLe, a, b)
#define PLUME_DCHECK_GT(a, b) PLUME_DCHECK_OP_(checkGt, a, b)
#define PLUME_DCHECK_GE(a, b) PLUME_DCHECK_OP_(checkGe, a, b)
#endif
