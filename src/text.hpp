// The core's set-up messages without a formatting library (the core links nothing but Eigen):
// text::format("{} = {} is out of range", key, value) with the placeholders the messages use -
// {} (a number as its shortest round-trip digits, exponent form below 1e-4 and from 1e16, as
// fmt prints it), {:g}, {:.Ng} and {:.Nf} (printf's %g, %.Ng, %.Nf). Only at set-up: it allocates.
#pragma once

#include <algorithm>
#include <charconv>
#include <cstdio>
#include <cstdlib>
#include <string>
#include <string_view>
#include <type_traits>

namespace dexelmill::text {

// v as fmt's "{}" prints a double: the shortest digits that read back as v; fixed notation for
// decimal exponents -4 to 15, else d.ddde[+-]XX.
inline std::string shortest(double v) {
  char buf[64];
  const auto r = std::to_chars(buf, buf + sizeof buf, v, std::chars_format::scientific);
  std::string s(buf, r.ptr);
  const std::size_t e = s.find('e');
  if (e == std::string::npos) return s;  // inf, nan
  const int exp = std::atoi(s.c_str() + e + 1);
  if (exp < -4 || exp >= 16) {
    // to_chars writes at least two exponent digits with a sign, as fmt does.
    return s;
  }
  std::string digits, out;
  for (std::size_t i = 0; i < e; ++i) {
    if (s[i] == '-') out.push_back('-');
    else if (s[i] != '.') digits.push_back(s[i]);
  }
  const int point = exp + 1;  // digits before the decimal point
  const std::size_t n = digits.size();
  if (point <= 0) {
    out.append("0.").append(static_cast<std::size_t>(-point), '0').append(digits);
  } else if (static_cast<std::size_t>(point) >= n) {
    out.append(digits).append(static_cast<std::size_t>(point) - n, '0');
  } else {
    out.append(digits, 0, static_cast<std::size_t>(point)).push_back('.');
    out.append(digits, static_cast<std::size_t>(point), std::string::npos);
  }
  return out;
}

namespace detail {

// One argument, in the form a placeholder needs.
struct Arg {
  bool is_text = false, is_integer = false;
  std::string_view text;
  long long integer = 0;
  double number = 0.0;
};

template <class T>
Arg arg(const T& v) {
  Arg a;
  if constexpr (std::is_convertible_v<const T&, std::string_view>) {
    a.is_text = true;
    a.text = std::string_view(v);
  } else if constexpr (std::is_same_v<T, bool>) {
    a.is_text = true;
    a.text = v ? "true" : "false";
  } else if constexpr (std::is_integral_v<T>) {
    a.is_integer = true;
    a.integer = static_cast<long long>(v);
    a.number = static_cast<double>(v);
  } else {
    static_assert(std::is_floating_point_v<T>, "text::format takes text, integers and numbers");
    a.number = static_cast<double>(v);
  }
  return a;
}

// spec: what stands after ':' in the placeholder ("" for {}).
inline void put(std::string& out, const Arg& a, std::string_view spec) {
  if (a.is_text) {
    out += a.text;
    return;
  }
  if (spec.empty()) {
    out += a.is_integer ? std::to_string(a.integer) : shortest(a.number);
    return;
  }
  // {:g}, {:.4g}, {:.0f}: printf's conversion of the same spec.
  char f[16] = "%";
  spec.copy(f + 1, std::min(spec.size(), sizeof f - 2));
  char buf[64];
  std::snprintf(buf, sizeof buf, f, a.number);
  out += buf;
}

}  // namespace detail

// Replaces each {} or {:spec} in `pattern` with the next argument, in order.
template <class... A>
std::string format(std::string_view pattern, const A&... args) {
  const detail::Arg list[] = {detail::Arg{}, detail::arg(args)...};
  std::string out;
  std::size_t next = 1;
  for (std::size_t i = 0; i < pattern.size(); ++i) {
    if (pattern[i] == '{') {
      const std::size_t close = pattern.find('}', i);
      std::string_view inner = pattern.substr(i + 1, close - i - 1);
      if (!inner.empty() && inner.front() == ':') inner.remove_prefix(1);
      if (next < sizeof...(A) + 1) detail::put(out, list[next], inner);
      ++next;
      i = close;
    } else {
      out += pattern[i];
    }
  }
  return out;
}

}  // namespace dexelmill::text
