// The units that reports show (parser/compiler.hpp). A unit is informative
// (`unit "m"` on a definition, declaration or constraint): there is no
// dimensional analysis; a constraint or objective without one takes that of
// the names it is written with, when they agree.
#include "parser/compiler.hpp"

#include <string>

namespace ivm::spec {

std::string Compiler::unit_of(const Stmt& s) const {
  return s.has_unit ? std::string(ast_.text(s.file, s.unit_begin, s.unit_end)) : std::string();
}

std::string Compiler::name_unit(std::uint32_t expr_id) const {
  const Expr& x = ast_.exprs[expr_id];
  if (x.kind != ExprKind::Name) return {};
  const auto it = names_.find(std::string(ast_.name_of(x)));
  return it == names_.end() ? std::string() : it->second.unit;
}

std::string Compiler::magnitude_unit(std::uint32_t expr_id) const {
  const Expr& x = ast_.exprs[expr_id];
  if (x.kind == ExprKind::Name) return name_unit(expr_id);
  if (x.kind != ExprKind::Call) return {};
  // Functions whose value has the unit of their arguments.
  const std::string_view f = ast_.name_of(x);
  if (f != "abs" && f != "max" && f != "min" && f != "norm") return {};
  std::string unit;
  for (std::uint32_t k = 0; k < x.count; ++k) {
    const std::string u = magnitude_unit(ast_.kids[x.first + k]);
    if (u.empty() || (!unit.empty() && u != unit)) return {};
    unit = u;
  }
  return unit;
}

std::string Compiler::bounds_unit(const Stmt& s, const std::vector<std::size_t>& operands) const {
  std::string unit;
  for (std::size_t k : operands) {
    const std::string u = name_unit(s.exprs[k]);
    if (u.empty()) continue;
    if (!unit.empty() && u != unit) return {};
    unit = u;
  }
  return unit;
}

std::string Compiler::constraint_unit(const Stmt& s, int operand, const std::string& own_unit) const {
  if (!own_unit.empty() || operand < 0) return own_unit;
  const std::string unit = name_unit(s.exprs[static_cast<std::size_t>(operand)]);
  if (!unit.empty()) return unit;
  std::vector<std::size_t> bounds;
  for (std::size_t k = 0; k < s.exprs.size(); ++k)
    if (static_cast<int>(k) != operand) bounds.push_back(k);
  return bounds_unit(s, bounds);
}

}  // namespace ivm::spec
