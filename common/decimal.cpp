#include "common/decimal.h"

#include <algorithm>
#include <charconv>
#include <cmath>
#include <cstdlib>
#include <limits>
#include <stdexcept>

namespace swarmgrid {
namespace {

__extension__ typedef __int128 Int128;  // exact comparison across scales

constexpr int kMaxScale = 18;
constexpr int64_t kMaxMantissa = 999'999'999'999'999'999;  // < 10^18

int64_t pow10(int n) {
  int64_t p = 1;
  for (int i = 0; i < n; ++i) p *= 10;
  return p;
}

[[noreturn]] void out_of_range() {
  throw std::invalid_argument(
      "decimal value out of range (at most 18 significant digits and 18 decimal places).");
}

int64_t checked_mul(int64_t a, int64_t b) {
  int64_t r = 0;
  if (__builtin_mul_overflow(a, b, &r) || r > kMaxMantissa || r < -kMaxMantissa) out_of_range();
  return r;
}

int64_t checked_add(int64_t a, int64_t b) {
  int64_t r = 0;
  if (__builtin_add_overflow(a, b, &r) || r > kMaxMantissa || r < -kMaxMantissa) out_of_range();
  return r;
}

}  // namespace

Decimal::Decimal(int64_t mantissa, int scale) : mantissa_(mantissa), scale_(scale) {
  if (mantissa_ > kMaxMantissa || mantissa_ < -kMaxMantissa) out_of_range();
  while (scale_ > 0 && mantissa_ % 10 == 0) {
    mantissa_ /= 10;
    --scale_;
  }
  if (mantissa_ == 0) scale_ = 0;
  // Negative scales (huge integers) are folded into the mantissa.
  while (scale_ < 0) {
    mantissa_ = checked_mul(mantissa_, 10);
    ++scale_;
  }
  if (scale_ > kMaxScale) out_of_range();
}

Decimal Decimal::from_int(int64_t value) {
  return Decimal(value, 0);
}

Decimal Decimal::parse(std::string_view text) {
  auto bad = [&]() -> Decimal {
    throw std::invalid_argument("\"" + std::string(text) + "\" is not a decimal number.");
  };
  size_t i = 0;
  bool negative = false;
  if (i < text.size() && (text[i] == '+' || text[i] == '-')) negative = text[i++] == '-';
  int64_t mantissa = 0;
  int scale = 0;
  int digits = 0;
  bool seen_point = false;
  bool any_digit = false;
  for (; i < text.size(); ++i) {
    char c = text[i];
    if (c >= '0' && c <= '9') {
      any_digit = true;
      if (mantissa == 0 && c == '0') {
        if (seen_point) ++scale;  // leading zeros after the point only shift
        continue;
      }
      if (++digits > 18) out_of_range();
      mantissa = mantissa * 10 + (c - '0');
      if (seen_point) ++scale;
    } else if (c == '.' && !seen_point) {
      seen_point = true;
    } else {
      break;
    }
  }
  if (!any_digit) return bad();
  int exponent = 0;
  if (i < text.size() && (text[i] == 'e' || text[i] == 'E')) {
    ++i;
    auto [ptr, ec] = std::from_chars(text.data() + i + (i < text.size() && text[i] == '+'),
                                     text.data() + text.size(), exponent);
    if (ec != std::errc() || ptr != text.data() + text.size()) return bad();
    i = text.size();
  }
  if (i != text.size()) return bad();
  if (exponent > 36 || exponent < -36) out_of_range();
  return Decimal(negative ? -mantissa : mantissa, scale - exponent);
}

Decimal Decimal::from_double(double value) {
  if (!std::isfinite(value)) {
    throw std::invalid_argument("a decimal value must be a finite number.");
  }
  char buffer[64];
  auto [ptr, ec] = std::to_chars(buffer, buffer + sizeof buffer, value);  // shortest round trip
  if (ec != std::errc()) out_of_range();
  return parse(std::string_view(buffer, static_cast<size_t>(ptr - buffer)));
}

std::string Decimal::str() const {
  std::string digits = std::to_string(mantissa_ < 0 ? -mantissa_ : mantissa_);
  if (scale_ > 0) {
    if (static_cast<int>(digits.size()) <= scale_) {
      digits.insert(0, static_cast<size_t>(scale_) - digits.size() + 1, '0');
    }
    digits.insert(digits.size() - static_cast<size_t>(scale_), 1, '.');
  }
  return mantissa_ < 0 ? "-" + digits : digits;
}

double Decimal::to_double() const {
  return std::strtod(str().c_str(), nullptr);
}

int64_t Decimal::to_int() const {
  if (scale_ != 0) throw std::invalid_argument(str() + " is not a whole number.");
  return mantissa_;
}

Decimal Decimal::operator+(const Decimal& other) const {
  int scale = std::max(scale_, other.scale_);
  int64_t a = checked_mul(mantissa_, pow10(scale - scale_));
  int64_t b = checked_mul(other.mantissa_, pow10(scale - other.scale_));
  return Decimal(checked_add(a, b), scale);
}

Decimal Decimal::operator-() const {
  return Decimal(-mantissa_, scale_);
}

Decimal Decimal::operator-(const Decimal& other) const {
  return *this + (-other);
}

Decimal Decimal::times(int64_t k) const {
  return Decimal(checked_mul(mantissa_, k), scale_);
}

std::strong_ordering operator<=>(const Decimal& a, const Decimal& b) {
  // Compare a − b's sign using 128-bit arithmetic so that no range is lost.
  int scale = std::max(a.scale_, b.scale_);
  Int128 x = static_cast<Int128>(a.mantissa_) * pow10(scale - a.scale_);
  Int128 y = static_cast<Int128>(b.mantissa_) * pow10(scale - b.scale_);
  if (x < y) return std::strong_ordering::less;
  if (x > y) return std::strong_ordering::greater;
  return std::strong_ordering::equal;
}

}  // namespace swarmgrid
