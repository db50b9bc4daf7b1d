// The grammar of the spec language (SPEC.md section 1), in Boost.Spirit X3.
//
// This is the only translation unit that includes X3 (it is heavy to
// compile). It turns the text of one file into statements whose expressions
// are stored in the flat arena of parser/ast.hpp: its semantic actions hand
// what their rules match to the AstBuilder (parser/ast_builder.hpp), which
// needs no X3. The compiler (parser/compiler.hpp) gives them meaning.
//
// ---- Language summary and the project's extensions --------------------------
//   file      := { section | include } [ "end" ]               (then end of file)
//   section   := "constants" { NAME "=" expr [ unit ] ";" }
//              | "let"       { NAME "=" expr [ unit ] ";" }
//              | ("uncertain" | "free" | "time") { NAME domain [ unit ] ";" }
//              | "constraints" { [ LABEL ":" ] relation [ unit ] ";" }
//              | "objective" { "minimize" expr ";" }
//   domain    := "in" "[" expr "," expr "]" | "=" expr "+-" expr
//   unit      := "unit" STRING        1..32 printable ASCII characters, no '"'
//   relation  := expr relop expr [ relop expr ]   (relop: <= < >= >, one direction)
//              | expr "in" "[" expr "," expr "]" | expr "!=" expr
//   expr      := product { ("+" | "-") product }         n-ary, left to right
//   product   := unary { ("*" | "/") unary }
//   unary     := { "-" | "+" } power                     -x^2 is -(x^2)
//   power     := postfix [ "^" exponent ]                x^2, x^-1, x^(-1); x^2^3 is an error
//   exponent  := [ "-" | "+" ] ( INTEGER | "(" exponent ")" )
//   postfix   := primary { "[" INDEX [ "," INDEX ] "]" } 1-based integer literals
//   primary   := NUMBER | NAME "(" [ expr { "," expr } ] ")" | NAME
//              | "(" expr ")" | "[" expr { "," expr } "]"
// Decisions where SPEC.md is silent:
//  * `^` takes an integer literal, optionally signed (`x^-1` is 1/x), possibly
//    in parentheses (`x^(-1)`, `x^((2))`); a real or symbolic exponent, in
//    parentheses or not, is an error that points to pow(x, y).
//  * `+-` is one token: `a +- b` in a let expression is an error; write
//    `a + -b` (with a space) for a plus a negated b.
//  * A constraint without a label is named "c<LINE>" (c<LINE>_<COLUMN> when
//    two unlabelled constraints share a line).
//  * Reserved words (constants uncertain time free let constraints objective
//    end include in minimize) and function names cannot be defined as names.
//    `unit` is not reserved: it is a name (a label, a constant, a variable)
//    except where a string literal follows it, which makes it the annotation.
//  * Brackets nested deeper than 256 are an error (checked before parsing, so
//    that neither this grammar nor the compiler can overflow the stack).
// Extension: `include "relative/path.ivm";` may stand between sections. It
// splices the sections of another file, whose path is relative to the
// including file; errors inside it name the included file. The section in
// progress ends at an include (restate the section keyword after it).
// Cycles and include depth beyond 16 are errors. See docs/language.md.
// Extension: `unit "m"` at the end of a definition, declaration or constraint
// (before the ';') is an informative unit for reports; no dimensional analysis.
// The constant expression of `--fix NAME=EXPR` is parsed by parse_expression.
#include "parser/ast_builder.hpp"

#include <boost/spirit/home/x3.hpp>

#include <string>
#include <utility>
#include <vector>

namespace ivm::spec {
namespace {

namespace x3 = boost::spirit::x3;

const char* const kReserved[] = {"constants", "uncertain", "time", "free",    "let",     "constraints",
                                 "objective", "end",       "include", "in", "minimize"};
const char* const kSectionWords[] = {"constants", "uncertain", "time", "free", "let",
                                     "constraints", "objective", "end", "include"};

template <std::size_t N>
bool word_in(std::string_view w, const char* const (&list)[N]) {
  for (const char* k : list)
    if (w == k) return true;
  return false;
}

// ---- tokens: small hand-written primitives, cheaper than X3 compositions -----
// Each scanner returns the end of its match, or `first` for no match.
template <class Scan>
struct token : x3::parser<token<Scan>> {
  using attribute_type = x3::unused_type;
  static bool const has_attribute = false;
  explicit token(Scan s) : scan(s) {}
  Scan scan;
  template <class Iterator, class Context, class RContext, class Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const& ctx, RContext&, Attribute&) const {
    x3::skip_over(first, last, ctx);
    const Iterator e = scan(first, last);
    if (e == first) return false;
    first = e;
    return true;
  }
};
template <class Scan>
token<Scan> make_token(Scan s) { return token<Scan>(s); }

It scan_word(It f, It l) {
  if (f == l || !is_ident_start(*f)) return f;
  It i = f + 1;
  while (i != l && is_ident_char(*i)) ++i;
  return i;
}

// Past whitespace and comments.
It skip_blank_chars(It i, It l) {
  while (i != l) {
    if (*i == ' ' || *i == '\t' || *i == '\n' || *i == '\r' || *i == '\f' || *i == '\v') {
      ++i;
    } else if (*i == '#') {
      while (i != l && *i != '\n') ++i;
    } else {
      break;
    }
  }
  return i;
}

// A name: an identifier that is not a reserved word. `unit` is a name unless
// a string literal follows it (then it is a unit annotation, `unit "m"`).
auto const tok_ident = make_token([](It f, It l) -> It {
  const It e = scan_word(f, l);
  const std::string_view w(f, static_cast<std::size_t>(e - f));
  if (e == f || word_in(w, kReserved)) return f;
  if (w == "unit") {
    const It next = skip_blank_chars(e, l);
    if (next != l && *next == '"') return f;
  }
  return e;
});

auto const tok_section = make_token([](It f, It l) -> It {
  const It e = scan_word(f, l);
  if (e == f || !word_in(std::string_view(f, static_cast<std::size_t>(e - f)), kSectionWords)) return f;
  return e;
});

template <std::size_t N>
auto kw(const char (&word)[N]) {
  return make_token([w = std::string_view(word, N - 1)](It f, It l) -> It {
    const It e = scan_word(f, l);
    return std::string_view(f, static_cast<std::size_t>(e - f)) == w ? e : f;
  });
}

// Decimal literal: digits [. digits] | . digits, then [e [+-] digits].
auto const tok_number = make_token([](It f, It l) -> It {
  It i = f;
  int digits = 0;
  while (i != l && is_digit(*i)) { ++i; ++digits; }
  if (i != l && *i == '.') {
    It j = i + 1;
    int frac = 0;
    while (j != l && is_digit(*j)) { ++j; ++frac; }
    if (digits + frac == 0) return f;  // a lone '.'
    digits += frac;
    i = j;
  }
  if (digits == 0) return f;
  if (i != l && (*i == 'e' || *i == 'E')) {
    It j = i + 1;
    if (j != l && (*j == '+' || *j == '-')) ++j;
    if (j == l || !is_digit(*j)) throw GrammarError{i, "malformed number: the exponent has no digits"};
    while (j != l && is_digit(*j)) ++j;
    i = j;
  }
  if (i != l && (is_ident_char(*i) || *i == '.')) throw GrammarError{i, "malformed number"};
  return i;
});

// Integer literal (exponent: optional sign; index: none). Anything that looks
// like a real number does not match, so that the caller's message applies.
It scan_integer(It f, It l, bool sign) {
  It i = f;
  if (sign && i != l && (*i == '-' || *i == '+')) {
    ++i;
    while (i != l && (*i == ' ' || *i == '\t')) ++i;
  }
  It d = i;
  while (i != l && is_digit(*i)) ++i;
  if (i == d) return f;
  if (i != l && (is_ident_char(*i) || *i == '.')) return f;
  return i;
}
// Exponent: [sign] (integer | '(' exponent ')'), blanks allowed inside the
// parentheses; no match for anything else (a real or a name, even in
// parentheses), so that the caller's message (use pow) applies.
It scan_exponent(It f, It l) {
  It i = f;
  int open = 0;
  for (;;) {
    if (i != l && (*i == '-' || *i == '+')) {
      ++i;
      while (i != l && (*i == ' ' || *i == '\t')) ++i;
    }
    if (i == l || *i != '(') break;
    ++open;
    i = skip_blank_chars(i + 1, l);
  }
  const It e = scan_integer(i, l, false);
  if (e == i) return f;
  i = e;
  for (; open > 0; --open) {
    i = skip_blank_chars(i, l);
    if (i == l || *i != ')') return f;
    ++i;
  }
  return i;
}
auto const tok_exponent = make_token([](It f, It l) { return scan_exponent(f, l); });
auto const tok_index = make_token([](It f, It l) { return scan_integer(f, l, false); });

auto const tok_string = make_token([](It f, It l) -> It {
  if (f == l || *f != '"') return f;
  It i = f + 1;
  while (i != l && *i != '"' && *i != '\n') ++i;
  if (i == l || *i != '"') return f;
  return i + 1;
});

// The string of a unit annotation: "..." with 1..kMaxUnitLength printable
// ASCII characters, not starting or ending with a space. No match (so that
// the caller's expectation names what is missing) when there is no quote.
auto const tok_unit = make_token([](It f, It l) -> It {
  if (f == l || *f != '"') return f;
  It i = f + 1;
  while (i != l && *i != '"') {
    const unsigned char c = static_cast<unsigned char>(*i);
    if (c == '\n' || c == '\r') break;
    if (c < 0x20 || c > 0x7e)
      throw GrammarError{i, "a unit is printable ASCII text (letters, digits, spaces and ^ / * . - and the like)"};
    ++i;
  }
  if (i == l || *i != '"') throw GrammarError{f, "unterminated unit string: missing the closing '\"'"};
  const auto n = i - (f + 1);
  if (n == 0) throw GrammarError{f, "empty unit: write the unit between the quotes, e.g. unit \"m\""};
  if (n > kMaxUnitLength)
    throw GrammarError{f, "unit too long (at most " + std::to_string(kMaxUnitLength) + " characters)"};
  if (f[1] == ' ') throw GrammarError{f + 1, "a unit must not start with a space"};
  if (i[-1] == ' ') throw GrammarError{i - 1, "a unit must not end with a space"};
  return i + 1;
});

// '+' that is not the '+-' of a tolerance.
auto const tok_plus = make_token([](It f, It l) -> It {
  if (f == l || *f != '+') return f;
  if (f + 1 != l && f[1] == '-') return f;
  return f + 1;
});

// Whitespace and comments: the skipper.
struct blank_parser : x3::parser<blank_parser> {
  using attribute_type = x3::unused_type;
  template <class Iterator, class Context, class RContext, class Attribute>
  bool parse(Iterator& first, Iterator const& last, Context const&, RContext&, Attribute&) const {
    Iterator i = first;
    while (i != last) {
      const char c = *i;
      if (c == ' ' || c == '\t' || c == '\n' || c == '\r' || c == '\f' || c == '\v') {
        ++i;
      } else if (c == '#') {
        while (i != last && *i != '\n') ++i;
      } else {
        break;
      }
    }
    if (i == first) return false;
    first = i;
    return true;
  }
};
blank_parser const blank{};

// ---- semantic actions: each hands what its rule matched to the AstBuilder ------
struct builder_tag;

template <class Ctx>
AstBuilder& builder(Ctx& ctx) { return *x3::get<builder_tag>(ctx); }
template <class Ctx>
Match matched(Ctx& ctx) { return {x3::_attr(ctx).begin(), x3::_attr(ctx).end()}; }

auto const a_number = [](auto& ctx) { builder(ctx).number(matched(ctx)); };
auto const a_name = [](auto& ctx) { builder(ctx).name(matched(ctx)); };
auto const a_mark = [](auto& ctx) { builder(ctx).mark(); };
auto const a_call_begin = [](auto& ctx) { builder(ctx).call_begin(matched(ctx)); };
auto const a_call_end = [](auto& ctx) { builder(ctx).call_end(matched(ctx)); };
auto const a_list_end = [](auto& ctx) { builder(ctx).list_end(matched(ctx)); };
auto const a_group = [](auto& ctx) { builder(ctx).index_group(matched(ctx)); };
auto const a_postfix = [](auto& ctx) { builder(ctx).postfix(matched(ctx)); };
auto const a_exp = [](auto& ctx) { builder(ctx).exponent(matched(ctx)); };
auto const a_chained_power = [](auto& ctx) {
  throw GrammarError{x3::_attr(ctx).begin(), "chained '^' is ambiguous: add parentheses, e.g. (x^2)^3"};
};
auto const a_power = [](auto& ctx) { builder(ctx).power(matched(ctx)); };
auto const a_unary = [](auto& ctx) { builder(ctx).unary(matched(ctx)); };
auto const a_chain_begin = [](auto& ctx) { builder(ctx).chain_begin(); };
auto const a_op_add = [](auto& ctx) { builder(ctx).chain_op('+'); };
auto const a_op_sub = [](auto& ctx) { builder(ctx).chain_op('-'); };
auto const a_op_mul = [](auto& ctx) { builder(ctx).chain_op('*'); };
auto const a_op_div = [](auto& ctx) { builder(ctx).chain_op('/'); };
template <ExprKind Kind>
struct chain_end {
  template <class Ctx>
  void operator()(Ctx& ctx) const { builder(ctx).chain_end(Kind, matched(ctx)); }
};

// Statements.
template <StmtKind Kind>
struct set_section {
  template <class Ctx>
  void operator()(Ctx& ctx) const { builder(ctx).section(Kind); }
};
auto const a_stmt_name = [](auto& ctx) { builder(ctx).stmt_name(matched(ctx)); };
auto const a_label = [](auto& ctx) { builder(ctx).label(matched(ctx)); };
auto const a_unit_keyword = [](auto& ctx) { builder(ctx).unit_keyword(matched(ctx)); };
auto const a_unit = [](auto& ctx) { builder(ctx).unit(matched(ctx)); };
auto const a_def = [](auto& ctx) { builder(ctx).definition(matched(ctx)); };
auto const a_form_range = [](auto& ctx) { builder(ctx).domain_form(DomainForm::Range); };
auto const a_form_tol = [](auto& ctx) { builder(ctx).domain_form(DomainForm::Tolerance); };
auto const a_dom = [](auto& ctx) { builder(ctx).declaration(matched(ctx)); };
template <RelOp Op>
struct relop_action {
  template <class Ctx>
  void operator()(Ctx& ctx) const { builder(ctx).relop(Op, matched(ctx)); }
};
auto const a_rel_in = [](auto& ctx) { builder(ctx).relation_form(RelForm::In); };
auto const a_rel_ne = [](auto& ctx) { builder(ctx).relation_form(RelForm::NotEqual); };
auto const a_con = [](auto& ctx) { builder(ctx).constraint(matched(ctx)); };
auto const a_obj = [](auto& ctx) { builder(ctx).objective(matched(ctx)); };
auto const a_include = [](auto& ctx) { builder(ctx).include(matched(ctx)); };

// ---- the grammar ------------------------------------------------------------------
x3::rule<struct expr_id> const expr = "expression";

auto const index_int = x3::rule<struct index_int_id>{"an integer index (indices are integer literals, from 1)"} =
    tok_index;
auto const exponent = x3::rule<struct exponent_id>{
    "an integer exponent after '^' (for a real exponent, write pow(x, y))"} = x3::raw[tok_exponent][a_exp];

auto const call = x3::raw[x3::raw[tok_ident >> '('][a_call_begin] > -(expr >> *(',' > expr)) > ')'][a_call_end];
auto const list = x3::raw[((x3::lit('[')[a_mark] > expr) >> *(',' > expr)) > ']'][a_list_end];
auto const paren = '(' > expr > ')';
auto const primary = x3::raw[tok_number][a_number] | call | x3::raw[tok_ident][a_name] | paren | list;
auto const group = x3::raw[((x3::lit('[') > index_int) >> -(',' > index_int)) > ']'][a_group];
auto const postfix = x3::raw[primary >> *group][a_postfix];
auto const power =
    x3::raw[postfix >> -((x3::lit('^') > exponent) >> -x3::raw[x3::lit('^')][a_chained_power])][a_power];
auto const unary = x3::raw[*(x3::lit('-') | x3::lit('+')) >> power][a_unary];
auto const product =
    x3::raw[unary[a_chain_begin] >> *((x3::lit('*')[a_op_mul] | x3::lit('/')[a_op_div]) > unary)][chain_end<ExprKind::Product>{}];
auto const sum =
    x3::raw[product[a_chain_begin] >> *((tok_plus[a_op_add] | x3::lit('-')[a_op_sub]) > product)][chain_end<ExprKind::Sum>{}];
auto const expr_def = sum;
BOOST_SPIRIT_DEFINE(expr)

auto const plus_minus = x3::rule<struct pm_id>{"'+-'"} = x3::lit("+-");
auto const bounds = '[' > expr > ',' > expr > ']';
auto const domain = x3::rule<struct domain_id>{"'in [lower, upper]' or '= value +- tolerance'"} =
    (kw("in") > bounds)[a_form_range] | (x3::lit('=') > expr > plus_minus > expr)[a_form_tol];
auto const relop = x3::raw[x3::lit("<=")][relop_action<RelOp::Le>{}] | x3::raw[x3::lit('<')][relop_action<RelOp::Lt>{}] |
                   x3::raw[x3::lit(">=")][relop_action<RelOp::Ge>{}] | x3::raw[x3::lit('>')][relop_action<RelOp::Gt>{}];
auto const comparison =
    x3::rule<struct comparison_id>{"a comparison ('<=', '<', '>=', '>', 'in [lower, upper]' or '!= 0')"} =
        ((relop > expr) >> -(relop > expr)) | (kw("in") > bounds)[a_rel_in] | (x3::lit("!=") > expr)[a_rel_ne];

auto const unit_string = x3::rule<struct unit_string_id>{"a unit in double quotes after 'unit', e.g. unit \"m\""} =
    x3::raw[tok_unit][a_unit];
auto const unit = x3::raw[kw("unit")][a_unit_keyword] > unit_string;

auto const def_stmt = x3::rule<struct def_id>{"a definition 'NAME = expression;'"} =
    x3::raw[x3::raw[tok_ident][a_stmt_name] > '=' > expr > -unit > ';'][a_def];
auto const dom_stmt =
    x3::rule<struct dom_id>{"a declaration 'NAME in [lower, upper];' or 'NAME = value +- tolerance;'"} =
        x3::raw[x3::raw[tok_ident][a_stmt_name] > domain > -unit > ';'][a_dom];
auto const con_stmt = x3::rule<struct con_id>{"a constraint"} =
    x3::raw[(-x3::raw[tok_ident >> ':'][a_label] >> (expr > comparison)) > -unit > ';'][a_con];
auto const obj_stmt = x3::rule<struct obj_id>{"'minimize EXPRESSION;'"} = x3::raw[kw("minimize") > expr > ';'][a_obj];

auto const stop = tok_section | x3::eoi;
auto const section =
    (kw("constants")[set_section<StmtKind::Constant>{}] >> *((!stop) > def_stmt)) |
    (kw("let")[set_section<StmtKind::Let>{}] >> *((!stop) > def_stmt)) |
    (kw("uncertain")[set_section<StmtKind::Uncertain>{}] >> *((!stop) > dom_stmt)) |
    (kw("free")[set_section<StmtKind::Free>{}] >> *((!stop) > dom_stmt)) |
    (kw("time")[set_section<StmtKind::Time>{}] >> *((!stop) > dom_stmt)) |
    (kw("constraints") >> *((!stop) > con_stmt)) | (kw("objective") >> *((!stop) > obj_stmt));
auto const file_name = x3::rule<struct file_name_id>{"a file name in double quotes"} = tok_string;
auto const include = x3::raw[kw("include") > file_name > ';'][a_include];
auto const end_of_file = x3::rule<struct eof_id>{"end of file after 'end'"} = x3::eoi;
auto const top_end = x3::rule<struct top_end_id>{
    "a section keyword (constants, uncertain, time, free, let, constraints, objective, end) or include"} = x3::eoi;
auto const spec_file = (*(section | include) >> -(kw("end") > end_of_file)) > top_end;

// A lone expression (the value of --fix NAME=EXPR).
auto const expression_end = x3::rule<struct expression_end_id>{"an operator or the end of the expression"} = x3::eoi;
auto const lone_expression = x3::eps > expr > expression_end;

// Runs `parser` over the whole of ast.files[file]; syntax errors become
// SpecErrors (fail). `at_end`: appended to a syntax error at the end of the
// text.
template <class Parser>
void run_parser(Ast& ast, std::uint32_t file, AstBuilder& b, const Parser& parser, const char* at_end) {
  const std::string& text = ast.files[file].text;
  It first = text.data();
  It const last = text.data() + text.size();
  try {
    const bool ok = x3::phrase_parse(first, last, x3::with<builder_tag>(&b)[parser], blank);
    if (!ok) fail(ast, file, skip_blanks(text, b.offset(first)), "syntax error");
  } catch (const x3::expectation_failure<It>& e) {
    const std::uint32_t at = skip_blanks(text, b.offset(e.where()));
    std::string which = e.which();
    // Unnamed compositions have no readable description.
    if (which.find("boost") != std::string::npos) which = "valid syntax";
    std::string what = "expected " + which;
    if (at >= text.size()) what += at_end;
    fail(ast, file, at, what);
  } catch (const GrammarError& e) {
    fail(ast, file, b.offset(e.where), e.what);
  }
}

}  // namespace

std::vector<Stmt> parse_file(Ast& ast, std::uint32_t file) {
  AstBuilder b(ast, file);
  run_parser(ast, file, b, spec_file, " before the end of the file");
  return b.take_statements();
}

std::uint32_t parse_expression(Ast& ast, std::uint32_t file) {
  AstBuilder b(ast, file);
  run_parser(ast, file, b, lone_expression, " before the end of the expression");
  return b.last_expression();
}

}  // namespace ivm::spec
