#include "parser/ast_builder.hpp"

namespace ivm::spec {

AstBuilder::AstBuilder(Ast& ast, std::uint32_t file)
    : ast_(&ast), file_(file), base_(ast.files[file].text.data()) {}

std::pair<std::uint32_t, std::uint32_t> AstBuilder::span(Match m) const {
  std::uint32_t b = skip_blanks(text(), offset(m.begin));
  const std::uint32_t e = offset(m.end);
  return {b > e ? e : b, e};
}

std::pair<std::uint32_t, std::uint32_t> AstBuilder::leading_word(Match m) const {
  const std::uint32_t b = skip_blanks(text(), offset(m.begin));
  std::uint32_t e = b;
  while (e < text().size() && is_ident_char(text()[e])) ++e;
  return {b, e};
}

Expr AstBuilder::make(ExprKind k, std::pair<std::uint32_t, std::uint32_t> sp) const {
  Expr x;
  x.kind = k;
  x.file = file_;
  x.begin = sp.first;
  x.end = sp.second;
  return x;
}

void AstBuilder::push(const Expr& x) {
  ast_->exprs.push_back(x);
  stack_.push_back(static_cast<std::uint32_t>(ast_->exprs.size() - 1));
}

void AstBuilder::take_kids(Expr& x, std::size_t m) {
  x.first = static_cast<std::uint32_t>(ast_->kids.size());
  x.count = static_cast<std::uint32_t>(stack_.size() - m);
  ast_->kids.insert(ast_->kids.end(), stack_.begin() + static_cast<std::ptrdiff_t>(m), stack_.end());
  ast_->kid_ops.resize(ast_->kids.size(), 0);
  stack_.resize(m);
}

// ---- expressions ----------------------------------------------------------------

void AstBuilder::number(Match m) { push(make(ExprKind::Number, span(m))); }

void AstBuilder::name(Match m) {
  Expr x = make(ExprKind::Name, span(m));
  x.name_begin = x.begin;
  x.name_end = x.end;
  push(x);
}

void AstBuilder::mark() { markers_.push_back(static_cast<std::uint32_t>(stack_.size())); }

void AstBuilder::call_begin(Match m) {
  call_names_.push_back(leading_word(m));
  markers_.push_back(static_cast<std::uint32_t>(stack_.size()));
}

void AstBuilder::call_end(Match m) {
  Expr x = make(ExprKind::Call, span(m));
  x.name_begin = call_names_.back().first;
  x.name_end = call_names_.back().second;
  call_names_.pop_back();
  const std::size_t mk = markers_.back();
  markers_.pop_back();
  take_kids(x, mk);
  push(x);
}

void AstBuilder::list_end(Match m) {
  Expr x = make(ExprKind::List, span(m));
  const std::size_t mk = markers_.back();
  markers_.pop_back();
  take_kids(x, mk);
  push(x);
}

void AstBuilder::index_group(Match m) {
  const auto sp = span(m);
  IndexGroup g;
  g.begin = sp.first;
  g.end = sp.second;
  std::uint32_t i = sp.first + 1;  // after '['
  const std::string_view t = text();
  // The digits only (the grammar matched integer literals); capped, so that
  // a huge index is out of range rather than an overflow.
  auto read = [&](long long& v, std::uint32_t& pos) {
    i = skip_blanks(t, i);
    pos = i;
    v = 0;
    while (i < sp.second && is_digit(t[i])) {
      if (v < 1000000000LL) v = v * 10 + (t[i] - '0');
      ++i;
    }
    i = skip_blanks(t, i);
  };
  read(g.i, g.i_pos);
  g.n = 1;
  if (i < sp.second && t[i] == ',') {
    ++i;
    read(g.j, g.j_pos);
    g.n = 2;
  }
  groups_.push_back(g);
}

void AstBuilder::postfix(Match m) {
  if (groups_.empty()) return;
  Expr x = make(ExprKind::Index, span(m));
  x.group_first = static_cast<std::uint32_t>(ast_->groups.size());
  x.group_count = static_cast<std::uint32_t>(groups_.size());
  ast_->groups.insert(ast_->groups.end(), groups_.begin(), groups_.end());
  groups_.clear();
  take_kids(x, stack_.size() - 1);
  push(x);
}

void AstBuilder::exponent(Match m) {
  const auto sp = span(m);
  const std::string_view t = text();
  // Signs, parentheses and blanks around the digits (the grammar's scan_exponent).
  bool neg = false;
  long long v = 0;
  for (std::uint32_t i = sp.first; i < sp.second; ++i) {
    const char c = t[i];
    if (c == '#') {
      while (i + 1 < sp.second && t[i + 1] != '\n') ++i;
    } else if (c == '-') {
      neg = !neg;
    } else if (is_digit(c)) {
      v = v * 10 + (c - '0');
      if (v > 1000000) throw GrammarError{base_ + sp.first, "exponent too large (at most 1000000 in magnitude)"};
    }
  }
  has_exp_ = true;
  exp_ = neg ? -v : v;
  exp_pos_ = sp.first;
}

void AstBuilder::power(Match m) {
  if (!has_exp_) return;
  Expr x = make(ExprKind::Power, span(m));
  x.exponent = exp_;
  x.exponent_pos = exp_pos_;
  has_exp_ = false;
  take_kids(x, stack_.size() - 1);
  push(x);
}

// A run of signs is one Neg when it has an odd number of '-', else nothing.
void AstBuilder::unary(Match m) {
  const auto sp = span(m);
  const std::string_view t = text();
  std::uint32_t i = sp.first;
  int neg = 0;
  while (i < sp.second && (t[i] == '-' || t[i] == '+')) {
    if (t[i] == '-') neg ^= 1;
    i = skip_blanks(t, i + 1);
  }
  if (!neg) return;
  Expr x = make(ExprKind::Neg, sp);
  take_kids(x, stack_.size() - 1);
  push(x);
}

void AstBuilder::chain_begin() { markers_.push_back(static_cast<std::uint32_t>(stack_.size() - 1)); }

void AstBuilder::chain_op(char op) { ops_.push_back(op); }

void AstBuilder::chain_end(ExprKind kind, Match m) {
  const std::size_t mk = markers_.back();
  markers_.pop_back();
  const std::size_t n = stack_.size() - mk;
  if (n == 1) return;
  Expr x = make(kind, span(m));
  take_kids(x, mk);
  ast_->kid_ops[x.first] = kind == ExprKind::Sum ? '+' : '*';
  for (std::size_t k = 1; k < n; ++k) ast_->kid_ops[x.first + k] = ops_[ops_.size() - (n - 1) + (k - 1)];
  ops_.resize(ops_.size() - (n - 1));
  push(x);
}

// ---- statements -------------------------------------------------------------------

void AstBuilder::stmt_name(Match m) {
  const auto w = leading_word(m);
  cur_.has_name = true;
  cur_.name_begin = w.first;
  cur_.name_end = w.second;
}

void AstBuilder::label(Match m) {
  const auto w = leading_word(m);
  cur_.has_name = true;
  cur_.name_begin = w.first;
  cur_.name_end = w.second;
  cur_.body_begin = skip_blanks(text(), offset(m.end));
}

void AstBuilder::unit_keyword(Match m) { cur_.unit_keyword = span(m).first; }

void AstBuilder::unit(Match m) {
  const auto sp = span(m);  // "..." with its quotes
  cur_.has_unit = true;
  cur_.unit_begin = sp.first + 1;
  cur_.unit_end = sp.second - 1;
}

void AstBuilder::definition(Match m) { finish_stmt(section_, span(m), 1); }

void AstBuilder::declaration(Match m) { finish_stmt(section_, span(m), 2); }

void AstBuilder::relop(RelOp op, Match m) {
  cur_.relops.push_back(op);
  cur_.relop_pos.push_back(span(m).first);
}

void AstBuilder::constraint(Match m) {
  const auto sp = span(m);
  if (!cur_.has_name) cur_.body_begin = sp.first;
  std::size_t n = 2;
  if (cur_.rform == RelForm::In) n = 3;
  else if (cur_.rform == RelForm::Compare) n = cur_.relops.size() + 1;
  finish_stmt(StmtKind::Constraint, sp, n);
}

void AstBuilder::objective(Match m) { finish_stmt(StmtKind::Objective, span(m), 1); }

void AstBuilder::include(Match m) {
  const auto sp = span(m);
  // include "path" ;  -> the path between the quotes
  const std::string_view t = text();
  const std::size_t q1 = t.find('"', sp.first);
  const std::size_t q2 = t.find('"', q1 + 1);
  cur_.has_name = true;
  cur_.name_begin = static_cast<std::uint32_t>(q1 + 1);
  cur_.name_end = static_cast<std::uint32_t>(q2);
  finish_stmt(StmtKind::Include, sp, 0);
}

void AstBuilder::finish_stmt(StmtKind kind, std::pair<std::uint32_t, std::uint32_t> sp, std::size_t operands) {
  cur_.kind = kind;
  cur_.file = file_;
  cur_.begin = sp.first;
  cur_.end = sp.second;
  // The statement span includes the ';' (and the unit): drop them.
  if (cur_.has_unit && cur_.unit_keyword >= cur_.begin && cur_.unit_keyword < cur_.end) cur_.end = cur_.unit_keyword;
  else if (cur_.end > cur_.begin && text()[cur_.end - 1] == ';') --cur_.end;
  while (cur_.end > cur_.begin && (text()[cur_.end - 1] == ' ' || text()[cur_.end - 1] == '\t' ||
                                   text()[cur_.end - 1] == '\n' || text()[cur_.end - 1] == '\r'))
    --cur_.end;
  cur_.exprs.assign(stack_.end() - static_cast<std::ptrdiff_t>(operands), stack_.end());
  stack_.resize(stack_.size() - operands);
  out_.push_back(std::move(cur_));
  cur_ = Stmt{};
}

}  // namespace ivm::spec
