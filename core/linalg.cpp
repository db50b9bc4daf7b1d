// Interval linear algebra: determinant enclosure, linear solve, regularity.
//
// Scheme (every function below runs inside the caller's RoundingUpward guard):
//  * Eigen, on doubles, builds preconditioners from midpoint matrices (an LU
//    with partial pivoting, an approximate inverse). These doubles are just
//    numbers: rigour never depends on how accurate they are.
//  * Everything that claims to enclose is then computed in interval
//    arithmetic, or with double operations whose rounding direction is known:
//    magnitudes are non-negative, so in upward mode a sum of products of
//    magnitudes is an upper bound of the exact value.
//  * No pivoting decomposition is run on intervals: the interval Gaussian
//    elimination below only ever sees a preconditioned matrix close to the
//    identity and takes its pivots in order.
#include "core/linalg.hpp"

#include <Eigen/LU>

#include <algorithm>
#include <cmath>

namespace ivm {

DMatrix mid(const IMatrix& M) {
  DMatrix m(M.rows(), M.cols());
  for (Eigen::Index i = 0; i < M.rows(); ++i)
    for (Eigen::Index j = 0; j < M.cols(); ++j) m(i, j) = M(i, j).mid();
  return m;
}

namespace {

using Eigen::Index;

template <class Mat>
bool any_empty(const Mat& M) {
  for (Index i = 0; i < M.size(); ++i)
    if (M.data()[i].is_empty()) return true;
  return false;
}

template <class Mat>
bool all_bounded(const Mat& M) {
  for (Index i = 0; i < M.size(); ++i)
    if (!M.data()[i].is_bounded()) return false;
  return true;
}

bool all_finite(const DMatrix& A) {
  for (Index i = 0; i < A.size(); ++i)
    if (!std::isfinite(A.data()[i])) return false;
  return true;
}

// Products of a double matrix and an interval matrix; doubles are exact
// degenerate intervals, so these are ordinary interval products.
IMatrix mul(const DMatrix& A, const IMatrix& B) {
  IMatrix R(A.rows(), B.cols());
  for (Index i = 0; i < A.rows(); ++i)
    for (Index j = 0; j < B.cols(); ++j) {
      Interval s(0.0);
      for (Index k = 0; k < A.cols(); ++k) s += Interval(A(i, k)) * B(k, j);
      R(i, j) = s;
    }
  return R;
}

IMatrix mul(const IMatrix& A, const DMatrix& B) {
  IMatrix R(A.rows(), B.cols());
  for (Index i = 0; i < A.rows(); ++i)
    for (Index j = 0; j < B.cols(); ++j) {
      Interval s(0.0);
      for (Index k = 0; k < A.cols(); ++k) s += A(i, k) * Interval(B(k, j));
      R(i, j) = s;
    }
  return R;
}

IVector mul(const DMatrix& A, const IVector& b) {
  IVector r(A.rows());
  for (Index i = 0; i < A.rows(); ++i) {
    Interval s(0.0);
    for (Index k = 0; k < A.cols(); ++k) s += Interval(A(i, k)) * b(k);
    r(i) = s;
  }
  return r;
}

IMatrix degenerate(const DMatrix& A) {
  IMatrix R(A.rows(), A.cols());
  for (Index i = 0; i < A.size(); ++i) R.data()[i] = Interval(A.data()[i]);
  return R;
}

// Approximate inverse of mid(M), in doubles. False if it is not finite.
bool mid_inverse(const IMatrix& M, DMatrix& C) {
  const DMatrix A = mid(M);
  if (!all_finite(A)) return false;
  Eigen::PartialPivLU<DMatrix> lu(A);
  for (Index i = 0; i < A.rows(); ++i)
    if (!(lu.matrixLU()(i, i) != 0.0)) return false;
  C = lu.inverse();
  return all_finite(C);
}

// Magnitude matrix |I - A|, upper bounds (magnitudes are exact).
DMatrix mag_identity_minus(const IMatrix& A) {
  DMatrix Q(A.rows(), A.cols());
  for (Index i = 0; i < A.rows(); ++i)
    for (Index j = 0; j < A.cols(); ++j)
      Q(i, j) = (Interval(i == j ? 1.0 : 0.0) - A(i, j)).mag();
  return Q;
}

// Looks for a positive vector v with Q v <= q v, q < 1 (Q >= 0 entrywise):
// a weighted infinity norm in which Q is a contraction, so rho(Q) <= q < 1.
// The first candidate is v = 1 (the plain infinity norm); then a few power
// iterations move v towards the Perron vector of Q (which also covers the
// cases that only the 1-norm or a diagonal scaling would prove).
// The returned q is an upper bound (upward rounding of non-negative terms).
bool contraction_weights(const DMatrix& Q, DVector& v, double& q) {
  const Index n = Q.rows();
  if (!all_finite(Q)) return false;
  v = DVector::Ones(n);
  for (int it = 0; it < 40; ++it) {
    DVector w(n);
    double qmax = 0.0, wmax = 0.0;
    for (Index i = 0; i < n; ++i) {
      double s = 0.0;
      for (Index j = 0; j < n; ++j) s += Q(i, j) * v(j);  // upward: >= exact
      w(i) = s;
      qmax = std::max(qmax, s / v(i));                     // upward: >= exact
      wmax = std::max(wmax, s);
    }
    if (qmax < 1.0) {
      q = qmax;
      return true;
    }
    if (!std::isfinite(wmax) || !(wmax > 0.0)) return false;
    for (Index i = 0; i < n; ++i) v(i) = w(i) / wmax + 1e-6;  // keep v > 0
  }
  return false;
}

// det of the interval matrix B by Gaussian elimination without pivoting
// (B is a preconditioned, near-identity matrix). For every real matrix in B
// the same elimination run on reals has its pivots inside the interval
// pivots, hence its determinant inside their product. Empty if a pivot may
// vanish (the caller treats that as failure).
Interval det_no_pivoting(IMatrix B) {
  const Index n = B.rows();
  Interval det(1.0);
  for (Index k = 0; k < n; ++k) {
    const Interval piv = B(k, k);
    if (piv.is_empty() || piv.contains_zero()) return Interval::empty();
    det *= piv;
    for (Index i = k + 1; i < n; ++i) {
      const Interval f = B(i, k) / piv;
      for (Index j = k + 1; j < n; ++j) B(i, j) -= f * B(k, j);
    }
  }
  return det;
}

// det(M) = sign(P) det(B) / det(XU), with P mid(M) ~ L U, XL ~ L^-1 forced
// unit lower triangular (det 1 exactly), XU ~ U^-1 forced upper triangular,
// and B = XL P M XU enclosed in interval arithmetic.
Interval det_preconditioned(const IMatrix& M) {
  const Index n = M.rows();
  const DMatrix A = mid(M);
  if (!all_finite(A)) return Interval::entire();
  Eigen::PartialPivLU<DMatrix> lu(A);
  const DMatrix& LU = lu.matrixLU();
  for (Index i = 0; i < n; ++i)
    if (!(LU(i, i) != 0.0) || !std::isfinite(LU(i, i))) return Interval::entire();
  const DMatrix I = DMatrix::Identity(n, n);
  DMatrix XL = LU.triangularView<Eigen::UnitLower>().solve(I);
  DMatrix XU = LU.triangularView<Eigen::Upper>().solve(I);
  for (Index i = 0; i < n; ++i)
    for (Index j = 0; j < n; ++j) {
      if (j > i) XL(i, j) = 0.0;
      if (j == i) XL(i, j) = 1.0;
      if (j < i) XU(i, j) = 0.0;
    }
  if (!all_finite(XL) || !all_finite(XU)) return Interval::entire();
  // XL * P permutes the columns of XL: an exact double computation.
  const DMatrix XLP = XL * lu.permutationP();
  const double sign = lu.permutationP().determinant();
  Interval det_xu(1.0);
  for (Index i = 0; i < n; ++i) det_xu *= Interval(XU(i, i));
  if (det_xu.is_empty() || det_xu.contains_zero()) return Interval::entire();
  const Interval det_b = det_no_pivoting(mul(mul(XLP, M), XU));
  if (det_b.is_empty()) return Interval::entire();
  const Interval d = Interval(sign) * det_b / det_xu;
  return d.is_empty() ? Interval::entire() : d;
}

// Naive cofactor formulas (rigorous; sharper than preconditioning for wide
// small matrices).
Interval det_naive(const IMatrix& M) {
  switch (M.rows()) {
    case 1: return M(0, 0);
    case 2: return M(0, 0) * M(1, 1) - M(0, 1) * M(1, 0);
    case 3:
      return M(0, 0) * (M(1, 1) * M(2, 2) - M(1, 2) * M(2, 1)) -
             M(0, 1) * (M(1, 0) * M(2, 2) - M(1, 2) * M(2, 0)) +
             M(0, 2) * (M(1, 0) * M(2, 1) - M(1, 1) * M(2, 0));
    default: return Interval::entire();
  }
}

// Intersection of two enclosures of the same non-empty set; if they do not
// meet (impossible unless something is wrong), keep the hull (conservative).
Interval meet(const Interval& a, const Interval& b) {
  const Interval r = intersect(a, b);
  return r.is_empty() ? hull(a, b) : r;
}

// Rohn's vertex test (the seed's section 5): M is regular iff the 2^(2n-1)
// vertex matrices A_yz (entry lo if y_i z_j = 1, hi otherwise) have
// determinants of one sign. Used for small n only.
bool rohn_regular(const IMatrix& M) {
  const Index n = M.rows();
  int sign = 0;
  IMatrix V(n, n);
  for (unsigned y = 0; y < (1u << (n - 1)); ++y)  // y_0 = +1 (A_yz = A_-y-z)
    for (unsigned z = 0; z < (1u << n); ++z) {
      for (Index i = 0; i < n; ++i)
        for (Index j = 0; j < n; ++j) {
          const bool yi = i == 0 ? false : ((y >> (i - 1)) & 1u);
          const bool zj = (z >> j) & 1u;
          V(i, j) = Interval(yi == zj ? M(i, j).lo() : M(i, j).hi());
        }
      const Interval d = enclose_det(V);
      const int s = d.lo() > 0.0 ? 1 : d.hi() < 0.0 ? -1 : 0;
      if (s == 0 || (sign != 0 && s != sign)) return false;
      sign = s;
    }
  return true;
}

// M square, non-empty, bounded.
bool prove_regular(const IMatrix& M) {
  const Index n = M.rows();
  if (n == 0) return true;
  DMatrix C;
  if (mid_inverse(M, C)) {
    DVector v;
    double q;
    if (contraction_weights(mag_identity_minus(mul(C, M)), v, q)) return true;
  }
  return n <= 4 && rohn_regular(M);
}

// The centred forms S_left = C K(m) + sum (C dK_v) dev_v and
// S_right = K(m) C + sum (dK_v C) dev_v, C = mid(K(m))^-1. For every p in
// the box, C K(p) is in S_left and K(p) C in S_right (mean-value theorem per
// entry, then inclusion isotonicity). The seed's example (13)-(20) needs
// S_right (its symbolic product is K A); S_left is tried as well.
bool centered_forms(const IMatrix& Km, const std::vector<IMatrix>& dK,
                    const std::vector<Interval>& dev, DMatrix& C, IMatrix& SL, IMatrix& SR) {
  const Index n = Km.rows();
  if (!mid_inverse(Km, C)) return false;
  SL = mul(C, Km);
  SR = mul(Km, C);
  for (std::size_t v = 0; v < dK.size(); ++v) {
    const IMatrix L = mul(C, dK[v]), R = mul(dK[v], C);
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) {
        SL(i, j) += L(i, j) * dev[v];
        SR(i, j) += R(i, j) * dev[v];
      }
  }
  return !any_empty(SL) && !any_empty(SR);
}

enum class Check { ok, empty, bad };

Check check_centered(const IMatrix& Km, const std::vector<IMatrix>& dK,
                     const std::vector<Interval>& dev) {
  const Index n = Km.rows();
  if (Km.cols() != n || dK.size() != dev.size()) return Check::bad;
  bool empty = any_empty(Km);
  bool bounded = all_bounded(Km);
  for (std::size_t v = 0; v < dK.size(); ++v) {
    if (dK[v].rows() != n || dK[v].cols() != n) return Check::bad;
    empty = empty || any_empty(dK[v]) || dev[v].is_empty();
    bounded = bounded && all_bounded(dK[v]) && dev[v].is_bounded();
  }
  if (empty) return Check::empty;
  return bounded ? Check::ok : Check::bad;
}

}  // namespace

Interval enclose_det(const IMatrix& M) {
  IVM_EXPECT_UPWARD();
  const Index n = M.rows();
  if (M.cols() != n) return Interval::entire();
  if (n == 0) return Interval(1.0);
  if (any_empty(M)) return Interval::empty();
  if (!all_bounded(M)) return Interval::entire();
  if (n == 1) return M(0, 0);
  const Interval pre = det_preconditioned(M);
  return n <= 3 ? meet(pre, det_naive(M)) : pre;
}

bool enclose_solve(const IMatrix& M, const IVector& rhs, IVector& x) {
  IVM_EXPECT_UPWARD();
  const Index n = rhs.size();
  x = IVector::Constant(n, Interval::entire());
  if (M.rows() != n || M.cols() != n) return false;
  if (n == 0) return true;
  if (any_empty(M) || any_empty(rhs)) {  // empty data: empty solution set
    x = IVector::Constant(n, Interval::empty());
    return true;
  }
  if (!all_bounded(M) || !all_bounded(rhs)) return false;
  if (n == 1) {  // the exact solution set
    if (M(0, 0).contains_zero()) return false;
    x(0) = rhs(0) / M(0, 0);
    return !x(0).is_empty();
  }

  DMatrix C;
  if (!mid_inverse(M, C)) return false;
  const DMatrix Am = mid(M);
  DVector bm(n);
  for (Index i = 0; i < n; ++i) bm(i) = rhs(i).mid();
  DVector xt = C * bm;
  xt += C * (bm - Am * xt);  // one refinement step (doubles, not rigorous)
  if (!all_finite(xt)) return false;

  // For A in M, b in rhs: e = A^-1 b - xt solves (C A) e = C (b - A xt),
  // with C A in Ap and C (b - A xt) in r.
  const IMatrix Ap = mul(C, M);
  IVector res(n);
  for (Index i = 0; i < n; ++i) {
    Interval s = rhs(i);
    for (Index j = 0; j < n; ++j) s -= M(i, j) * Interval(xt(j));
    res(i) = s;
  }
  const IVector r = mul(C, res);
  if (any_empty(Ap) || any_empty(r)) return false;

  // |I - C A| <= Q and Q v <= q v, q < 1: then C A is regular and
  // max_i |e_i| / v_i <= max_i |r_i| / v_i / (1 - q).
  DVector v;
  double q;
  if (!contraction_weights(mag_identity_minus(Ap), v, q)) return false;
  double rn = 0.0;
  for (Index i = 0; i < n; ++i) rn = std::max(rn, r(i).mag() / v(i));  // upward
  const double t = (Interval(rn) / (Interval(1.0) - Interval(q))).hi();
  if (!std::isfinite(t)) return false;
  IVector e(n);
  for (Index i = 0; i < n; ++i) {
    const double u = v(i) * t;  // upward
    e(i) = Interval(-u, u);
  }

  // Gauss-Seidel (Hansen-Sengupta) sweeps on (C A) e = r, each one keeping
  // every solution of every system in the box.
  for (int sweep = 0; sweep < 10; ++sweep) {
    double shrink = 0.0;
    for (Index i = 0; i < n; ++i) {
      if (Ap(i, i).contains_zero()) continue;
      Interval s = r(i);
      for (Index j = 0; j < n; ++j)
        if (j != i) s -= Ap(i, j) * e(j);
      const Interval ni = intersect(e(i), s / Ap(i, i));
      if (ni.is_empty()) return false;  // cannot happen in exact terms: give up
      const double w0 = e(i).hi() - e(i).lo();  // a heuristic, any rounding
      if (w0 > 0.0) shrink = std::max(shrink, 1.0 - (ni.hi() - ni.lo()) / w0);
      e(i) = ni;
    }
    if (shrink < 1e-3) break;
  }

  IVector out(n);
  for (Index i = 0; i < n; ++i) {
    out(i) = Interval(xt(i)) + e(i);
    if (out(i).is_empty()) return false;
  }
  x = out;
  return true;
}

bool is_regular(const IMatrix& M) {
  IVM_EXPECT_UPWARD();
  if (M.rows() != M.cols() || any_empty(M) || !all_bounded(M)) return false;
  return prove_regular(M);
}

bool is_regular_centered(const IMatrix& K_at_mid, const std::vector<IMatrix>& dK,
                         const std::vector<Interval>& dev) {
  IVM_EXPECT_UPWARD();
  if (check_centered(K_at_mid, dK, dev) != Check::ok) return false;
  if (K_at_mid.rows() == 0) return true;
  DMatrix C;
  IMatrix SL, SR;
  if (!centered_forms(K_at_mid, dK, dev, C, SL, SR)) return false;
  return prove_regular(SR) || prove_regular(SL);
}

Interval enclose_det_centered(const IMatrix& K_at_mid, const std::vector<IMatrix>& dK,
                              const std::vector<Interval>& dev) {
  IVM_EXPECT_UPWARD();
  const Check c = check_centered(K_at_mid, dK, dev);
  if (c == Check::empty) return Interval::empty();
  if (c == Check::bad) return Interval::entire();
  const Index n = K_at_mid.rows();
  if (n == 0) return Interval(1.0);

  // Plain mean-value enclosure of the matrix, then its determinant.
  IMatrix K = K_at_mid;
  for (std::size_t v = 0; v < dK.size(); ++v)
    for (Index i = 0; i < n; ++i)
      for (Index j = 0; j < n; ++j) K(i, j) += dK[v](i, j) * dev[v];
  Interval d = enclose_det(K);

  DMatrix C;
  IMatrix SL, SR;
  if (!centered_forms(K_at_mid, dK, dev, C, SL, SR)) return d;
  // det(K) = det(S) / det(C), det(C) enclosed rigorously (C is a double matrix).
  const Interval det_c = enclose_det(degenerate(C));
  if (det_c.is_empty() || det_c.contains_zero()) return d;
  const Interval dl = enclose_det(SL) / det_c;
  const Interval dr = enclose_det(SR) / det_c;
  if (!dl.is_empty()) d = meet(d, dl);
  if (!dr.is_empty()) d = meet(d, dr);
  return d;
}

}  // namespace ivm
