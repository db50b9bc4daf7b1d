// Building the syntax tree (parser/ast.hpp) from what the grammar matches:
// each semantic action of parser/grammar.cpp calls one method here with the
// text its rule matched. Private to parser/.
//
// This header does not include Spirit X3: the grammar stays the only
// translation unit that does (it is heavy to compile).
#pragma once

#include "parser/ast.hpp"

#include <cstdint>
#include <string>
#include <string_view>
#include <utility>
#include <vector>

namespace ivm::spec {

using It = const char*;

// An error detected inside a semantic action or a token scanner.
struct GrammarError {
  It where;
  std::string what;
};

inline bool is_ident_start(char c) { return (c >= 'a' && c <= 'z') || (c >= 'A' && c <= 'Z') || c == '_'; }
inline bool is_ident_char(char c) { return is_ident_start(c) || (c >= '0' && c <= '9'); }
inline bool is_digit(char c) { return c >= '0' && c <= '9'; }

// The text a rule matched, [begin, end); it may start with blanks, which
// the skipper passes before the first token.
struct Match {
  It begin, end;
};

// Expressions are built bottom-up on a stack of expression ids: a primary
// pushes itself, and a chain, call, list, index or power replaces its
// operands on top of the stack by itself. Markers say where the operands of
// a chain, call or list begin on the stack. Statements collect their
// operands from the stack when they end.
class AstBuilder {
 public:
  AstBuilder(Ast& ast, std::uint32_t file);

  // ---- expressions ----
  void number(Match m);
  void name(Match m);
  void mark();               // the operands of a list start here
  void call_begin(Match m);  // `NAME (`: the function's name; its arguments start here
  void call_end(Match m);
  void list_end(Match m);
  void index_group(Match m);  // `[i]` or `[i, j]` after a primary
  void postfix(Match m);      // a primary and its index groups, if any
  void exponent(Match m);     // the integer after '^' (signs and brackets around it)
  void power(Match m);        // a power, if an exponent was read
  void unary(Match m);        // the signs before a power, if any
  void chain_begin();         // the first operand of a chain is on top
  void chain_op(char op);     // '+', '-', '*' or '/' between operands
  void chain_end(ExprKind kind, Match m);  // a Sum or Product, if there are two operands or more

  // ---- statements ----
  void section(StmtKind kind) { section_ = kind; }
  void stmt_name(Match m);   // the name a statement defines or declares
  void label(Match m);       // `LABEL :` before a constraint
  void unit_keyword(Match m);
  void unit(Match m);        // the "..." of a unit annotation
  void definition(Match m);  // NAME = expr ;
  void domain_form(DomainForm f) { cur_.dform = f; }
  void declaration(Match m);  // NAME in [a, b] ;  or  NAME = v +- t ;
  void relop(RelOp op, Match m);
  void relation_form(RelForm f) { cur_.rform = f; }
  void constraint(Match m);
  void objective(Match m);
  void include(Match m);

  // ---- results ----
  std::vector<Stmt> take_statements() { return std::move(out_); }
  std::uint32_t last_expression() const { return stack_.back(); }
  std::uint32_t offset(It p) const { return static_cast<std::uint32_t>(p - base_); }

 private:
  std::string_view text() const { return ast_->files[file_].text; }
  // The matched span without its leading blanks.
  std::pair<std::uint32_t, std::uint32_t> span(Match m) const;
  // The identifier that starts the matched text.
  std::pair<std::uint32_t, std::uint32_t> leading_word(Match m) const;
  Expr make(ExprKind k, std::pair<std::uint32_t, std::uint32_t> sp) const;
  void push(const Expr& x);
  // Moves the operands from `m` to the top of the stack into the kids array.
  void take_kids(Expr& x, std::size_t m);
  void finish_stmt(StmtKind kind, std::pair<std::uint32_t, std::uint32_t> sp, std::size_t operands);

  Ast* ast_;
  std::uint32_t file_;
  It base_;
  std::vector<std::uint32_t> stack_;    // operands: expression ids
  std::vector<std::uint32_t> markers_;  // where a chain / call / list starts on `stack_`
  std::vector<char> ops_;               // pending chain operators
  std::vector<std::pair<std::uint32_t, std::uint32_t>> call_names_;
  std::vector<IndexGroup> groups_;      // index groups of the postfix in progress
  bool has_exp_ = false;
  long long exp_ = 0;
  std::uint32_t exp_pos_ = 0;
  StmtKind section_ = StmtKind::Constant;
  Stmt cur_;
  std::vector<Stmt> out_;
};

}  // namespace ivm::spec
