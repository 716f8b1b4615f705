#pragma once

#include <compare>
#include <cstdint>
#include <string>
#include <string_view>

namespace swarmgrid {

// An exact decimal number: mantissa · 10^(−scale), kept normalised (no trailing zero digits in
// the mantissa, scale ≥ 0). Axis values are decimals so that −1.0:0.1:1.0 gives exactly 21
// values that print as −1, −0.9, …, 1 and compare exactly (no 0.30000000000000004).
// Range: |mantissa| < 10^18, scale ≤ 18; arithmetic that leaves it throws std::invalid_argument.
class Decimal {
 public:
  Decimal() = default;
  static Decimal from_int(int64_t value);
  // Parses "-0.9", "3", "1.50", "2e-3", "+1E2". Throws std::invalid_argument for anything else
  // (the message quotes the text).
  static Decimal parse(std::string_view text);
  // The shortest decimal that round-trips to `value` (0.1 → 0.1, 1e-5 → 0.00001): the decimal a
  // person wrote when the JSON parser turned it into a double. Throws for NaN and infinities.
  static Decimal from_double(double value);

  // Shortest plain form: "-0.9", "1", "0", "12.25" (never an exponent, never "-0").
  std::string str() const;
  // The double nearest to the exact value (strtod of str()), so Decimal::parse("0.3").to_double()
  // == 0.3 as written in C++.
  double to_double() const;
  bool is_integer() const { return scale_ == 0; }
  // The value as an integer; throws std::invalid_argument when it is not a whole number.
  int64_t to_int() const;

  int64_t mantissa() const { return mantissa_; }
  int scale() const { return scale_; }

  Decimal operator+(const Decimal& other) const;
  Decimal operator-(const Decimal& other) const;
  Decimal operator-() const;
  // Exact integer multiple: value · k.
  Decimal times(int64_t k) const;
  bool is_zero() const { return mantissa_ == 0; }
  bool is_negative() const { return mantissa_ < 0; }

  friend bool operator==(const Decimal& a, const Decimal& b) = default;
  friend std::strong_ordering operator<=>(const Decimal& a, const Decimal& b);

 private:
  Decimal(int64_t mantissa, int scale);  // normalises
  int64_t mantissa_ = 0;
  int scale_ = 0;
};

}  // namespace swarmgrid
