// The differential fuzzer's random specs: see differential_generator.hpp.
#include "support/differential_generator.hpp"

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <string>
#include <vector>

namespace ivm::test::differential {

namespace {

// A nonnegative decimal literal, in every spelling the language accepts.
std::string random_literal(Random& r) {
  switch (r.pick(12)) {
    case 0: return std::to_string(r.pick(10));
    case 1: return "0.5";
    case 2: return "0.1";
    case 3: return "0.01";
    case 4: return "." + std::to_string(1 + r.pick(9));
    case 5: return std::to_string(1 + r.pick(5)) + ".";
    case 6: return "1e-" + std::to_string(1 + r.pick(4));
    case 7: return std::to_string(1 + r.pick(9)) + "." + std::to_string(r.pick(100)) + (r.pick(2) ? "E+0" : "e-1");
    case 8: return "2.5e1";
    case 9: return r.pick(4) == 0 ? "1e-60" : "1e16";
    default: return fmt_g(r.uniform(0, 4), 1 + r.pick(17));
  }
}

class Generator {
 public:
  Generator(Spec& s, Random& r) : s_(s), r_(r) {}

  int leaf() {
    const int c = r_.pick(20);
    if (c < 13) return s_.ar.var(r_.pick(static_cast<int>(s_.vars.size())));
    if (c < 19) return s_.ar.lit(random_literal(r_));
    return s_.ar.pi();
  }

  int tree(int depth) {
    if (depth == 0 || r_.pick(10) < 2) return leaf();
    Arena& a = s_.ar;
    const int c = r_.pick(14 + kFnCount);  // 4 arithmetic, neg, the functions, 4 binary, 5 powers
    if (c < 4) return a.bin(static_cast<K>(static_cast<int>(K::Add) + c), tree(depth - 1), tree(depth - 1));
    if (c == 4) return a.neg(tree(depth - 1));
    if (c < 5 + kFnCount) return a.un(static_cast<Fn>(c - 5), tree(depth - 1));
    if (c == 5 + kFnCount) return a.bin(K::Atan2, tree(depth - 1), tree(depth - 1));
    if (c == 6 + kFnCount) return a.bin(K::Min, tree(depth - 1), tree(depth - 1));
    if (c == 7 + kFnCount) return a.bin(K::Max, tree(depth - 1), tree(depth - 1));
    if (c == 8 + kFnCount) return a.bin(K::Pow, tree(depth - 1), tree(depth - 1));
    return a.pown(tree(depth - 1), r_.pick(8) - 3);  // -3 .. 4
  }

  int signed_lit() {
    const int l = s_.ar.lit(fmt_g(r_.uniform(0.05, 3), 1 + r_.pick(4)));
    return r_.pick(2) ? s_.ar.neg(l) : l;
  }
  int rvar() { return s_.ar.var(r_.pick(static_cast<int>(s_.vars.size()))); }

  // A sum of c_i * x_i + c0 over a random subset of the variables.
  int affine() {
    Arena& a = s_.ar;
    int e = a.bin(K::Mul, signed_lit(), a.var(0));
    for (std::size_t i = 1; i < s_.vars.size(); ++i)
      if (r_.pick(2)) e = a.bin(K::Add, e, a.bin(K::Mul, signed_lit(), a.var(static_cast<int>(i))));
    if (r_.pick(2)) e = a.bin(K::Add, e, signed_lit());
    return e;
  }

  // Families with known extremes: at the ends, at a corner, at a peak inside.
  int family() {
    Arena& a = s_.ar;
    switch (r_.pick(14)) {
      case 0: return rvar();                                      // a variable: extremes at its ends
      case 1: return affine();                                    // at corners
      case 2: return a.un(Fn::Exp, affine());                     // monotone
      case 3: return a.un(Fn::Atan, affine());
      case 4: return a.un(Fn::Log, a.bin(K::Add, a.var(0), a.lit("1e-60")));
      case 5: return a.pown(affine(), 3);
      case 6: return a.un(Fn::Sin, a.bin(K::Add, a.bin(K::Mul, a.lit(fmt_g(r_.uniform(1, 8), 3)), a.var(0)), a.lit(fmt_g(r_.uniform(0, 3), 2))));
      case 7: return a.bin(K::Add, a.bin(K::Mul, a.lit(fmt_g(r_.uniform(0.5, 2), 2)), a.un(Fn::Cos, a.bin(K::Mul, a.pi(), a.var(0)))), rvar());
      case 8: return a.un(Fn::Sqr, affine());                     // minimum inside
      case 9: return a.neg(a.pown(a.bin(K::Sub, a.var(0), a.lit(fmt_g(r_.uniform(-0.5, 1.5), 3))), 2));
      case 10: return a.bin(K::Mul, a.var(0), a.bin(K::Sub, a.lit("1"), a.var(0)));
      // Jumps: sign changes without a zero unless the value at the jump is 0.
      case 11: return a.bin(K::Add, a.un(Fn::Sign, affine()), a.lit(fmt_g(r_.uniform(0, 1.5), 2)));
      case 12: return a.bin(K::Atan2, affine(), a.neg(a.lit(fmt_g(r_.uniform(0.1, 2), 2))));
      default: return a.bin(K::Add, rvar(), a.bin(K::Mul, a.lit(fmt_g(r_.uniform(0.01, 1), 2)), rvar()));
    }
  }

  int expression() {
    int e = r_.pick(3) == 0 ? family() : tree(1 + r_.pick(4));
    if (!s_.ar.uses_var(e)) e = s_.ar.bin(K::Add, e, rvar());
    return e;
  }

  // A bound variable-free of undefined points (for `e <= g(T, u)`).
  int variable_bound() {
    Arena& a = s_.ar;
    int g = a.bin(K::Mul, signed_lit(), rvar());
    if (r_.pick(2)) g = a.bin(K::Add, g, a.un(r_.pick(2) ? Fn::Sin : Fn::Cos, rvar()));
    if (r_.pick(3) == 0) g = a.bin(K::Add, g, a.un(Fn::Sqr, rvar()));
    return g;
  }

 private:
  Spec& s_;
  Random& r_;
};

// A decimal just beyond (dir = +1) or short of (dir = -1) x, or x itself.
std::string near(double x, int dir, Random& r) {
  static const double rel[] = {1e-1, 1e-3, 1e-6, 1e-9, 1e-12, 1e-15, 0};
  const double d = rel[r.pick(7)] * std::max(std::fabs(x), 1.0);
  double v = x + dir * d;
  if (r.pick(5) == 0) return fmt_g(v, 1 + r.pick(4));  // a short decimal, either side
  if (!std::isfinite(v)) v = x;
  return fmt_g(v, 17);
}

}  // namespace

Spec random_spec(Random& r) {
  Spec s;
  // Domains: short decimals, often not doubles (0.1), sometimes wide.
  auto end_pair = [&](std::string& a, std::string& b) {
    static const char* nice[] = {"0", "1", "-1", "0.5", "2", "-0.25", "0.1", "3", "-2", "0.3", "1e-3", "0.75"};
    for (;;) {
      a = r.pick(2) ? nice[r.pick(12)] : fmt_g(r.uniform(-3, 3), 1 + r.pick(4));
      b = r.pick(2) ? nice[r.pick(12)] : fmt_g(r.uniform(-3, 3), 1 + r.pick(4));
      if (std::strtod(a.c_str(), nullptr) < std::strtod(b.c_str(), nullptr)) return;
    }
  };
  std::string a, b;
  switch (r.pick(5)) {
    case 0: s.declare("T", ivm::VarKind::Time, "0", "1", false, true); s.time_line = false; break;
    case 1: end_pair(a, b); s.declare("tau", ivm::VarKind::Time, a, b, false); break;
    default:
      if (r.pick(2)) s.declare("T", ivm::VarKind::Time, "0", "1", false);
      else { end_pair(a, b); s.declare("T", ivm::VarKind::Time, a, b, false); }
  }
  const int extra = r.pick(4);  // 0 to 3 more variables
  for (int i = 0; i < extra; ++i) {
    const bool is_free = r.pick(3) == 0;
    const std::string name = (is_free ? "f" : "u") + std::to_string(i + 1);
    if (!is_free && r.pick(2)) {
      static const char* tol[] = {"1e-4", "0.01", "0.5", "1", "0.001"};
      s.declare(name, ivm::VarKind::Uncertain, fmt_g(r.uniform(-2, 2), 1 + r.pick(3)), tol[r.pick(5)], true);
    } else {
      end_pair(a, b);
      s.declare(name, is_free ? ivm::VarKind::Free : ivm::VarKind::Uncertain, a, b, false);
    }
  }
  // The first variables' names must be known to the text printer before any
  // constraint is added: they are (declare fills s.vars).
  Generator g(s, r);
  const int nq = r.pick(5) == 0 ? 2 + r.pick(2) : 1;
  for (int k = 0; k < nq; ++k) {
    const int e = g.expression();
    const Form f = static_cast<Form>(r.pick(static_cast<int>(Form::Count)));
    const bool var_bound = f != Form::In && f != Form::NeZero && r.pick(5) == 0;
    int gb = var_bound ? g.variable_bound() : -1;
    // The sampled extremes of e (or of e - g for a variable bound).
    const int probe = gb >= 0 ? s.ar.bin(K::Sub, e, gb) : e;
    double lo = INFINITY, hi = -INFINITY;
    {
      Random sampler(r.pick(1 << 30));
      const std::vector<Sample> pts = make_samples(s, sampler);
      PointSetter ps(s);
      Evaluator ev(s.ar);
      for (const auto& p : pts) {
        ev.eval(ps.at(p));
        const IV& v = ev.value(probe);
        if (v.def != Def::Yes) continue;
        const double m = v.mid_d();
        if (!std::isfinite(m)) continue;
        lo = std::min(lo, m);
        hi = std::max(hi, m);
      }
    }
    if (!(lo <= hi)) { lo = -1; hi = 1; }
    // Bounds just inside or just outside the sampled range.
    const std::string up = near(hi, r.pick(2) ? 1 : -1, r), down = near(lo, r.pick(2) ? -1 : 1, r);
    auto bound = [&](const std::string& c) {
      const int l = literal_node(s.ar, c);
      return gb >= 0 ? s.ar.bin(K::Add, gb, l) : l;
    };
    switch (f) {
      case Form::Le: case Form::Lt: case Form::CGe: case Form::CGt:
        s.constrain(f, e, bound(up)); break;
      case Form::Ge: case Form::Gt: case Form::CLe: case Form::CLt:
        s.constrain(f, e, bound(down)); break;
      case Form::NeZero:
        s.constrain(f, e, -1); break;
      case Form::NeC: {
        // A value crossed inside, or one beyond the range.
        const std::string c = r.pick(2) ? fmt_g(lo + (hi - lo) * r.uniform(0, 1), 1 + r.pick(17)) : r.pick(2) ? up : down;
        s.constrain(f, e, bound(c));
        break;
      }
      default: {
        std::string l = down, h = up;
        if (std::strtod(l.c_str(), nullptr) > std::strtod(h.c_str(), nullptr)) std::swap(l, h);
        s.constrain(f, e, bound(l), bound(h));
      }
    }
  }
  return s;
}

}  // namespace ivm::test::differential
