// Expressions to Dag nodes (parser/compiler.hpp): numbers, names, the
// operator chains, powers, lists, indexing, and the matrix algebra that
// expands into scalar nodes (products, det, solve). Function calls are in
// functions.cpp.
#include "parser/compiler.hpp"

#include "core/interval_eigen.hpp"
#include "core/linalg.hpp"

#include <string>
#include <utility>

namespace ivm::spec {

std::string shape_name(const Value& x) {
  if (x.scalar()) return x.vector1 ? "a 1-vector" : "a scalar";
  if (x.vector()) return "a " + std::to_string(x.rows) + "-vector";
  return "a " + std::to_string(x.rows) + "x" + std::to_string(x.cols) + " matrix";
}

Value Compiler::eval(std::uint32_t id) {
  try {
    return eval_expr(id);
  } catch (const NodeLimitError&) {
    // The innermost expression being compiled when the limit was reached.
    error(ast_.exprs[id], node_limit_message(b_.max_nodes()));
  }
}

Value Compiler::eval_expr(std::uint32_t id) {
  const Expr& x = ast_.exprs[id];
  if (b_.requested() > kMaxNodes) error(x, "the spec is too large (more than 30 million expression nodes)");
  switch (x.kind) {
    case ExprKind::Number: return eval_number(x);
    case ExprKind::Name: return eval_name(x);
    case ExprKind::Neg: return map1(eval(ast_.kids[x.first]), [&](NodeId a) { return b_.unary(Op::Neg, a); });
    case ExprKind::Sum: return eval_sum(x);
    case ExprKind::Product: return eval_product(x);
    case ExprKind::Power: return eval_power(x);
    case ExprKind::Call: return eval_call(x);
    case ExprKind::List: return eval_list(x);
    case ExprKind::Index: return eval_index(x);
  }
  error(x, "internal error: unknown expression");
}

Value Compiler::eval_number(const Expr& x) {
  const std::string_view t = ast_.text(x.file, x.begin, x.end);
  const Interval v = enclose_decimal(t);
  if (v.is_empty()) error(x, "malformed number '" + std::string(t) + "'");
  if (!v.is_bounded()) error(x, "number '" + std::string(t) + "' is not finite (too large for a double)");
  return Value::of(b_.constant(v));
}

// A name of the spec, else (scope mode) one of the compiled spec's.
Value Compiler::eval_name(const Expr& x) {
  const std::string n(ast_.name_of(x));
  if (auto it = names_.find(n); it != names_.end()) {
    if (it->second.value.v.empty()) it->second.value = Value::of(b_.constant(it->second.predefined));
    return it->second.value;
  }
  if (scope_) {
    if (auto it = scope_->names.find(n); it != scope_->names.end()) {
      const ScopeEntry& e = it->second;
      if (!e.unusable.empty()) error(x, e.unusable);
      Value v;
      v.rows = e.rows;
      v.cols = e.cols;
      v.vector1 = e.vector1;
      for (const Interval& c : e.values) v.v.push_back(b_.constant(c));
      return v;
    }
  }
  unknown_name(x, n);
}

// Why the name is not known here: a function, defined later, the default
// time name under another time line, or nothing at all.
void Compiler::unknown_name(const Expr& x, const std::string& n) const {
  if (is_function(n)) error(x, "'" + n + "' is a function: write " + n + "(...)");
  if (auto it = later_.find(n); it != later_.end() && (it->second.first != x.file || it->second.second > x.begin))
    error(x, "'" + n + "' is used before its definition (" + where_text(it->second.first, it->second.second, x.file) +
                 ")");
  if (n == "T" && has_time_line_) error(x, "unknown name 'T' (the time line names the time parameter otherwise)");
  error(x, "unknown name '" + n + "'");
}

Value Compiler::eval_sum(const Expr& x) {
  Value acc = eval(ast_.kids[x.first]);
  for (std::uint32_t k = 1; k < x.count; ++k) {
    const std::uint32_t kid = ast_.kids[x.first + k];
    const char op = ast_.kid_ops[x.first + k];
    const Value v = eval(kid);
    if (acc.rows != v.rows || acc.cols != v.cols)
      error(ast_.exprs[kid], std::string("dimension mismatch: ") + shape_name(acc) + " " + op + " " + shape_name(v));
    for (std::size_t i = 0; i < acc.v.size(); ++i) acc.v[i] = op == '+' ? add(acc.v[i], v.v[i]) : sub(acc.v[i], v.v[i]);
    acc.vector1 = acc.vector1 || v.vector1;
  }
  return acc;
}

// Left to right: a * b is a matrix product (or a scaling), a / s divides
// by the scalar s.
Value Compiler::eval_product(const Expr& x) {
  Value acc = eval(ast_.kids[x.first]);
  for (std::uint32_t k = 1; k < x.count; ++k) {
    const std::uint32_t kid = ast_.kids[x.first + k];
    const Expr& kx = ast_.exprs[kid];
    const Value v = eval(kid);
    if (ast_.kid_ops[x.first + k] == '*') {
      acc = matmul(kx, acc, v);
    } else {
      if (!v.scalar()) error(kx, "the divisor must be a scalar, got " + shape_name(v));
      acc = map1(acc, [&](NodeId a) { return b_.binary(Op::Div, a, v.v[0]); });
    }
  }
  return acc;
}

Value Compiler::eval_power(const Expr& x) {
  const Value base = eval(ast_.kids[x.first]);
  const int n = static_cast<int>(x.exponent);
  return map1(base, [&](NodeId a) {
    if (n == 1) return a;
    if (n == 2) return b_.unary(Op::Sqr, a);
    return b_.pown(a, n);
  });
}

NodeId Compiler::eval_scalar(std::uint32_t id, const char* what) {
  const Value v = eval(id);
  if (!v.scalar()) error(ast_.exprs[id], std::string(what) + " must be a scalar, got " + shape_name(v));
  return v.v[0];
}

Value Compiler::map1(const Value& a, const std::function<NodeId(NodeId)>& f) {
  Value r = a;
  for (auto& n : r.v) n = f(n);
  return r;
}

Value Compiler::map2(const Expr& at, const Value& a, const Value& c, const std::string& op,
                     const std::function<NodeId(NodeId, NodeId)>& f) {
  if (a.scalar() && !c.scalar()) return map1(c, [&](NodeId y) { return f(a.v[0], y); });
  if (c.scalar() && !a.scalar()) return map1(a, [&](NodeId y) { return f(y, c.v[0]); });
  if (a.rows != c.rows || a.cols != c.cols)
    error(at, "dimension mismatch: " + op + " of " + shape_name(a) + " and " + shape_name(c));
  Value r = a;
  r.vector1 = a.vector1 || c.vector1;
  for (std::size_t i = 0; i < r.v.size(); ++i) r.v[i] = f(a.v[i], c.v[i]);
  return r;
}

Value Compiler::matmul(const Expr& at, const Value& a, const Value& c) {
  if (a.scalar() || c.scalar()) return map2(at, a, c, "*", [&](NodeId p, NodeId q) { return mul(p, q); });
  if (a.cols != c.rows)
    error(at, "dimension mismatch: " + shape_name(a) + " * " + shape_name(c) +
                  (a.vector() && c.vector() ? " (use dot(u, v) for a scalar product)" : ""));
  if (static_cast<double>(a.rows) * c.cols * a.cols > kMaxWork) error(at, "matrix product too large");
  Value r;
  r.rows = a.rows;
  r.cols = c.cols;
  r.v.resize(static_cast<std::size_t>(r.rows) * r.cols);
  for (int i = 0; i < r.rows; ++i)
    for (int j = 0; j < r.cols; ++j) {
      NodeId s = mul(a.at(i, 0), c.at(0, j));
      for (int k = 1; k < a.cols; ++k) s = add(s, mul(a.at(i, k), c.at(k, j)));
      r.v[static_cast<std::size_t>(i) * r.cols + j] = s;
    }
  return r;
}

// A constant matrix's determinant is enclosed here, once; otherwise a Det
// node.
NodeId Compiler::det(const Value& m) {
  const int n = m.rows;
  if (n == 1) return m.v[0];
  bool all_const = true;
  for (NodeId e : m.v) {
    if (b_.is_empty_constant(e)) return e;  // a certainly undefined entry
    all_const = all_const && is_const(e);
  }
  if (all_const) {
    IMatrix M(n, n);
    for (int i = 0; i < n; ++i)
      for (int j = 0; j < n; ++j) M(i, j) = b_.node(m.at(i, j)).value;
    RoundingUpward up;
    const Interval d = enclose_det(M);
    return b_.constant(d);
  }
  return b_.det(m.v, n);
}

std::vector<NodeId> Compiler::solve(const Value& m, const Value& rhs) {
  const int n = m.rows;
  if (n == 1) return {b_.binary(Op::Div, rhs.v[0], m.v[0])};
  return b_.solve(m.v, rhs.v, n);
}

// [a, b, c]: a vector of scalars, or a matrix whose rows are vectors (or
// 1 x n matrices, transpose(v)).
Value Compiler::eval_list(const Expr& x) {
  std::vector<Value> elems;
  elems.reserve(x.count);
  for (std::uint32_t k = 0; k < x.count; ++k) elems.push_back(eval(ast_.kids[x.first + k]));
  const int n = static_cast<int>(elems.size());
  if (static_cast<double>(n) * elems[0].v.size() > kMaxComponents) error(x, "vector or matrix too large");
  if (elems[0].scalar()) {
    Value r;
    r.rows = n;
    r.cols = 1;
    for (std::uint32_t k = 0; k < x.count; ++k) {
      if (!elems[k].scalar())
        error(ast_.exprs[ast_.kids[x.first + k]],
              "a vector's components must all be scalars (or all vectors for a matrix), got " + shape_name(elems[k]));
      r.v.push_back(elems[k].v[0]);
    }
    return r;
  }
  auto row_length = [](const Value& e) { return e.vector() ? e.rows : (e.rows == 1 ? e.cols : 0); };
  if (row_length(elems[0]) == 0)
    error(ast_.exprs[ast_.kids[x.first]], "a matrix row must be a vector, got " + shape_name(elems[0]));
  Value r;
  r.rows = n;
  r.cols = row_length(elems[0]);
  for (std::uint32_t k = 0; k < x.count; ++k) {
    if (row_length(elems[k]) != r.cols)
      error(ast_.exprs[ast_.kids[x.first + k]], "matrix rows must have the same length: expected a " +
                                                    std::to_string(r.cols) + "-vector, got " + shape_name(elems[k]));
    r.v.insert(r.v.end(), elems[k].v.begin(), elems[k].v.end());
  }
  return r;
}

// v[i], M[i] (row i, as a column vector), M[i, j]; chains left to right.
Value Compiler::eval_index(const Expr& x) {
  Value cur = eval(ast_.kids[x.first]);
  for (std::uint32_t g = 0; g < x.group_count; ++g) {
    const IndexGroup& ig = ast_.groups[x.group_first + g];
    auto check = [&](long long i, int n, std::uint32_t pos, const char* what) {
      if (i < 1 || i > n)
        error_at(x.file, pos, std::string(what) + " " + std::to_string(i) + " out of range 1.." + std::to_string(n) +
                                  " (indexing " + shape_name(cur) + ")");
    };
    if (cur.scalar() && cur.vector1) {  // a vector of one component
      check(ig.i, 1, ig.i_pos, ig.n == 1 ? "index" : "row index");
      if (ig.n != 1) check(ig.j, 1, ig.j_pos, "column index");
      cur = Value::of(cur.v[0]);
      continue;
    }
    if (cur.scalar()) error_at(x.file, ig.begin, "indexing a scalar");
    if (ig.n == 1) {
      if (cur.vector()) {
        check(ig.i, cur.rows, ig.i_pos, "index");
        cur = Value::of(cur.v[static_cast<std::size_t>(ig.i - 1)]);
      } else {  // a matrix: row i, as a column vector
        check(ig.i, cur.rows, ig.i_pos, "row index");
        Value r;
        r.rows = cur.cols;
        r.cols = 1;
        for (int j = 0; j < cur.cols; ++j) r.v.push_back(cur.at(static_cast<int>(ig.i - 1), j));
        cur = std::move(r);
      }
    } else {
      check(ig.i, cur.rows, ig.i_pos, "row index");
      check(ig.j, cur.cols, ig.j_pos, "column index");
      cur = Value::of(cur.at(static_cast<int>(ig.i - 1), static_cast<int>(ig.j - 1)));
    }
  }
  return cur;
}

}  // namespace ivm::spec
