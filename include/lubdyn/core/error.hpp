/// \file
/// \brief Errors and parameter checks: a rejected parameter names itself, its value and its range.
#pragma once

#include <cmath>
#include <sstream>
#include <stdexcept>
#include <string>
#include <string_view>

namespace lubdyn {

/// \brief A parameter outside its allowed range; the message names parameter, value and range.
class InvalidParameter : public std::invalid_argument {
public:
    using std::invalid_argument::invalid_argument;
};

/// \brief A numerical failure in a step (for example a resistance matrix that is not
/// positive definite); the message says where it happened.
class NumericalError : public std::runtime_error {
public:
    using std::runtime_error::runtime_error;
};

/// \brief Rejects `value` of parameter `name` unless `ok`; `allowed` describes the range.
template <class T>
void require_parameter(bool ok, std::string_view name, const T& value, std::string_view allowed) {
    if (ok) return;
    std::ostringstream msg;
    msg.precision(12);
    msg << "invalid parameter '" << name << "' = " << value << ": allowed " << allowed;
    throw InvalidParameter(msg.str());
}

/// \brief Requires a finite value > 0.
inline void require_positive(std::string_view name, double value) {
    require_parameter(std::isfinite(value) && value > 0.0, name, value, "a finite value > 0");
}

/// \brief Requires a finite value ≥ 0.
inline void require_non_negative(std::string_view name, double value) {
    require_parameter(std::isfinite(value) && value >= 0.0, name, value, "a finite value >= 0");
}

/// \brief Requires lo < value ≤ hi (or lo ≤ value ≤ hi with `closed_below`).
inline void require_in_range(std::string_view name, double value, double lo, double hi,
                             bool closed_below = false) {
    const bool above = closed_below ? value >= lo : value > lo;
    std::ostringstream range;
    range.precision(12);
    range << (closed_below ? "[" : "(") << lo << ", " << hi << "]";
    require_parameter(std::isfinite(value) && above && value <= hi, name, value, range.str());
}

}  // namespace lubdyn
