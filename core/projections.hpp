// Backward projections for HC4Revise. Each bwd_f(y, x...) contracts the
// arguments x to (a superset of) { x in x : f(x) in y } and returns false if
// that set is proven empty. Losing a solution is the one unforgivable bug:
// periodic inverses and even powers keep every branch.
// All must be called inside a RoundingUpward guard.
#pragma once

#include "core/interval.hpp"

namespace ivm {

bool bwd_add(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_sub(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_mul(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_div(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_neg(const Interval& y, Interval& a) noexcept;
bool bwd_sqr(const Interval& y, Interval& a) noexcept;
bool bwd_sqrt(const Interval& y, Interval& a) noexcept;
bool bwd_exp(const Interval& y, Interval& a) noexcept;
bool bwd_log(const Interval& y, Interval& a) noexcept;
bool bwd_sin(const Interval& y, Interval& a) noexcept;
bool bwd_cos(const Interval& y, Interval& a) noexcept;
bool bwd_tan(const Interval& y, Interval& a) noexcept;
bool bwd_asin(const Interval& y, Interval& a) noexcept;
bool bwd_acos(const Interval& y, Interval& a) noexcept;
bool bwd_atan(const Interval& y, Interval& a) noexcept;
bool bwd_sinh(const Interval& y, Interval& a) noexcept;
bool bwd_cosh(const Interval& y, Interval& a) noexcept;
bool bwd_tanh(const Interval& y, Interval& a) noexcept;
bool bwd_atan2(const Interval& r, Interval& y, Interval& x) noexcept;
bool bwd_abs(const Interval& y, Interval& a) noexcept;
bool bwd_sign(const Interval& y, Interval& a) noexcept;
bool bwd_min(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_max(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_pow(const Interval& y, Interval& a, Interval& b) noexcept;
bool bwd_pown(const Interval& y, Interval& a, int n) noexcept;

}  // namespace ivm
