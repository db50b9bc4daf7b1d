// The interpreter's control flow (gcode/interpreter.hpp): lines from the
// program and its subroutine files, O-word statements, subroutine calls and
// returns, and the parameters expressions read. It follows LinuxCNC's
// interp_o_word.cc: a remembered line is the start of an O-word line (a
// subroutine's `sub`, a loop's first line, an `if`), and control flow seeks
// back to it; skipping goes line by line to the O-word of a label.
#include "gcode/interpreter.hpp"

#include <cmath>
#include <filesystem>

namespace ivm::gcode::detail {

namespace {

// The deepest nesting of calls LinuxCNC allows (INTERP_SUB_ROUTINE_LEVELS).
constexpr std::size_t kMaxCallLevels = 10;
// A line longer than this is not a program a CAM tool wrote: it is refused
// rather than read into memory whole (LinuxCNC itself stops at 256 bytes).
constexpr std::size_t kMaxLineBytes = 65536;

// o100 or o<name>, as a label is written (not the name it is kept under).
std::string shown(const std::string& label) {
  const std::size_t hash = label.rfind('#');
  const std::string bare = hash == std::string::npos ? label : label.substr(hash + 1);
  const bool number = !bare.empty() && bare.find_first_not_of("0123456789") == std::string::npos;
  return number ? "o" + bare : "o<" + bare + ">";
}

std::string byte_hex(unsigned char c) {
  char buf[8];
  std::snprintf(buf, sizeof buf, "0x%02X", c);
  return buf;
}

// Bytes that never occur in a text program: NUL and the other control
// characters but tab, carriage return, form feed and vertical tab.
bool is_binary(unsigned char c) {
  return (c < 0x20 && c != '\t' && c != '\r' && c != '\f' && c != '\v') || c == 0x7f;
}

bool defines_flow(OKind k) { return k == OKind::sub || k == OKind::endsub || k == OKind::call || k == OKind::return_; }

}  // namespace

[[noreturn]] void Interpreter::error(const std::string& what) const { error_at(0, what); }

[[noreturn]] void Interpreter::error_at(std::size_t column, const std::string& what) const {
  throw GcodeError(sources_[static_cast<std::size_t>(current_)].file, line_, column ? column : column_, what);
}

// ---- lines ------------------------------------------------------------------------

// One line of the current source into `text`, without its line end; false
// at the source's end. Byte by byte up to kMaxLineBytes, so that a file with
// no line ends cannot make the reader hold it whole.
bool Interpreter::read_next_line(std::string& text) {
  text.clear();
  Source& src = sources_[static_cast<std::size_t>(current_)];
  line_pos_ = src.pos;
  std::streambuf* buf = src.in->rdbuf();
  if (!buf) return false;
  bool any = false;
  for (;;) {
    const int c = buf->sbumpc();
    if (c == std::char_traits<char>::eof()) {
      if (any) ++line_;
      return any;
    }
    if (src.pos != std::streampos(-1)) src.pos += 1;
    any = true;
    if (c == '\n') break;
    if (text.size() >= kMaxLineBytes) {
      ++line_;
      error_at(kMaxLineBytes + 1, "line longer than " + std::to_string(kMaxLineBytes) + " bytes");
    }
    text += static_cast<char>(c);
  }
  ++line_;
  return true;
}

bool Interpreter::step() {
  if (++lines_without_motion_ > options_.max_lines_without_motion)
    error(std::to_string(options_.max_lines_without_motion) + " lines run without a motion: the program loops without end");
  std::string text;
  if (!read_next_line(text)) {
    end_of_source();
    return !finished_;
  }
  if (!text.empty() && text.back() == '\r') text.pop_back();
  column_ = first_word_column(text);
  if (text.size() > kMaxLinuxcncLine)
    error_at(kMaxLinuxcncLine + 1, "a line of " + std::to_string(text.size()) + " characters: LinuxCNC reads at most " +
                                       std::to_string(kMaxLinuxcncLine) + " (\"Command too long\")");
  for (std::size_t i = 0; i < text.size(); ++i)
    if (is_binary(static_cast<unsigned char>(text[i])))
      error_at(i + 1, "not a text file: byte " + byte_hex(static_cast<unsigned char>(text[i])));
  if (skipping() && skipped_line(text)) return true;
  const std::size_t first = text.find_first_not_of(" \t\f\v");
  if (current_ == 0 && first != std::string::npos && text[first] == '%') {
    // The first % opens the program, the next one ends it; a % after
    // blocks with none before also ends it.
    if (opened_by_percent_ || seen_block_) finished_ = true;
    opened_by_percent_ = true;
    return !finished_;
  }
  const Line l = read_line(text, sources_[static_cast<std::size_t>(current_)].file, line_, *this);
  magic_comments(l);
  if (l.empty()) return true;
  seen_block_ = true;
  text_ = text;
  n_ = l.n;
  block_in_line_ = 0;
  if (l.o) {
    control(*l.o, text);
    return !finished_;
  }
  // LinuxCNC applies a line's parameter settings once it is read, before
  // the block is executed: the line's own words read the old values.
  for (const Assignment& a : l.assignments) assign(a);
  execute(text, l);
  return !finished_;
}

// ---- skipping -------------------------------------------------------------------------

// The name LinuxCNC gives a label: a subroutine's is global; a control
// label is local to the subroutine it is in (or being defined).
std::string Interpreter::full_label(const OStatement& o) const {
  if (defines_flow(o.kind)) return o.label;
  const std::string context = !frames_.empty() ? frames_.back().name : defining_sub_ ? sub_name_ : "";
  return context + "#" + o.label;
}

// While skipping: is this line skipped (true), or the O-word the skipping
// goes to (false: it is read and run)?
bool Interpreter::skipped_line(const std::string& text) {
  const std::optional<OWordAt> at = peek_o_word(text);
  if (!at) return true;
  if (skipping_to_sub_) return !(at->kind == OKind::sub && at->label == *skipping_to_sub_);
  // LinuxCNC's read_o: while skipping no call is made, and in a definition
  // only its endsub (or a return, which does nothing there) is read.
  if (at->kind == OKind::call) return true;
  if (defining_sub_ && frames_.empty()) {
    if (at->kind == OKind::sub) error("nested subroutine definition: " + shown(at->label) + " inside " + shown(sub_name_));
    if (at->kind != OKind::endsub && at->kind != OKind::return_) return true;
  }
  OStatement o;
  o.kind = at->kind;
  o.label = at->label;
  return full_label(o) != *skipping_o_;
}

void Interpreter::jump_to(const OLabel& at) {
  current_ = at.source;
  std::istream& in = *sources_[static_cast<std::size_t>(current_)].in;
  in.clear();
  in.seekg(at.pos);
  if (!in) error("cannot go back in the program to line " + std::to_string(at.line) + " (the stream cannot seek)");
  sources_[static_cast<std::size_t>(current_)].moved_to(at.pos);
  line_ = at.line - 1;
}

void Interpreter::end_of_source() {
  if (skipping_to_sub_) {
    // Told at the call, not at the end of the file where the search ended.
    const Frame& call = frames_.back();
    throw GcodeError(sources_[static_cast<std::size_t>(call.source)].file, call.line, call.column,
                     "subroutine " + shown(*skipping_to_sub_) + " not found: the program does not define it and no file " +
                         *skipping_to_sub_ + ".ngc is in the subroutine path");
  }
  if (current_ != 0) {
    const std::string name = frames_.empty() ? std::string("?") : frames_.back().name;
    error("the file ends inside subroutine " + shown(name) + " (no endsub)");
  }
  if (skipping_o_)
    error("the program ends while looking for " + shown(*skipping_o_) + " (from line " + std::to_string(skip_started_) +
          ")");
  if (!frames_.empty()) error("the program ends inside subroutine " + shown(frames_.back().name));
  finished_ = true;
}

// ---- O-words ---------------------------------------------------------------------------

void Interpreter::control(const OStatement& o, const std::string&) {
  const std::string full = full_label(o);
  auto remember = [&](OKind kind) {
    const auto it = labels_.find(full);
    if (it != labels_.end()) {
      if (it->second.line == line_ && it->second.source == current_) return;  // a loop come back
      error_at(o.column, "duplicate O-word label " + shown(o.label) + " (first at line " + std::to_string(it->second.line) + ")");
    }
    labels_[full] = OLabel{kind, current_, line_pos_, line_, -1};
  };
  auto existing = [&](std::initializer_list<OKind> kinds) -> OLabel& {
    const auto it = labels_.find(full);
    if (it == labels_.end()) error_at(o.column, "undefined O-word label " + shown(o.label) + " for '" + okind_name(o.kind) + "'");
    for (const OKind k : kinds)
      if (it->second.kind == k) return it->second;
    error_at(o.column, shown(o.label) + " " + okind_name(o.kind) + " has no matching " + okind_name(*kinds.begin()));
  };
  const double value = o.value.value_or(0);
  switch (o.kind) {
    case OKind::sub:
      if (skipping_to_sub_) {  // found where a call looks for it: defined now, entered
        remember(OKind::sub);
        skipping_o_.reset();
        skipping_to_sub_.reset();
      }
      if (!frames_.empty()) return;  // a call comes in here
      if (defining_sub_) error_at(o.column, "nested subroutine definition: " + shown(o.label) + " inside " + shown(sub_name_));
      remember(OKind::sub);
      skipping_o_ = full;
      skip_started_ = line_;
      defining_sub_ = true;
      sub_name_ = o.label;
      return;
    case OKind::endsub:
    case OKind::return_:
      if (frames_.empty()) {
        if (!defining_sub_) error_at(o.column, shown(o.label) + " " + okind_name(o.kind) + " outside a subroutine");
        if (o.kind == OKind::endsub) {
          skipping_o_.reset();
          defining_sub_ = false;
          sub_name_.clear();
        }
        return;
      }
      // LinuxCNC returns from the subroutine being run whatever the label.
      do_return(o);
      return;
    case OKind::call:
      call(o, full);
      return;
    case OKind::do_:
      skipping_o_.reset();
      if (!labels_.count(full)) remember(OKind::do_);
      return;
    case OKind::repeat: {
      remember(OKind::repeat);
      skipping_o_.reset();
      OLabel& at = labels_[full];
      if (at.repeat_left == -1) at.repeat_left = static_cast<int>(std::lround(std::min(value, 1e9)));
      if (at.repeat_left > 0) {
        --at.repeat_left;
      } else {
        skipping_o_ = full;
        skip_started_ = line_;
        at.repeat_left = -1;  // counted again if the loop is reached again
      }
      return;
    }
    case OKind::while_: {
      const auto it = labels_.find(full);
      if (it == labels_.end() || it->second.kind == OKind::while_) {
        remember(OKind::while_);
        skipping_o_.reset();
        if (value == 0) {
          skipping_o_ = full;
          skip_started_ = line_;
        }
        return;
      }
      // The end of a do loop.
      skipping_o_.reset();
      if (value != 0 && !doing_break_) jump_to(it->second);
      doing_break_ = false;
      return;
    }
    case OKind::if_:
      remember(OKind::if_);
      executed_if_ = value != 0;
      if (executed_if_) {
        skipping_o_.reset();
      } else {
        skipping_o_ = full;
        skip_started_ = line_;
      }
      return;
    case OKind::elseif:
      existing({OKind::if_});
      if (executed_if_) {
        skipping_o_ = full;
        skip_started_ = line_;
      } else if (value != 0) {
        skipping_o_.reset();
        executed_if_ = true;
      }
      return;
    case OKind::else_:
      existing({OKind::if_});
      if (executed_if_) {
        skipping_o_ = full;
        skip_started_ = line_;
      } else {
        skipping_o_.reset();
        executed_if_ = true;
      }
      return;
    case OKind::endif:
      existing({OKind::if_});
      skipping_o_.reset();
      executed_if_ = true;
      return;
    case OKind::break_:
      existing({OKind::while_, OKind::do_});
      skipping_o_ = full;
      skip_started_ = line_;
      doing_break_ = true;
      return;
    case OKind::continue_:
      existing({OKind::while_, OKind::do_});
      skipping_o_ = full;
      skip_started_ = line_;
      doing_continue_ = true;
      return;
    case OKind::endwhile:
    case OKind::endrepeat: {
      OLabel& at = existing({o.kind == OKind::endwhile ? OKind::while_ : OKind::repeat});
      if (skipping_o_ && *skipping_o_ == full) {  // the loop is left, or continued
        skipping_o_.reset();
        doing_break_ = false;
        if (!doing_continue_) return;
        doing_continue_ = false;
      }
      jump_to(at);
      return;
    }
  }
}

void Interpreter::call(const OStatement& o, const std::string& name) {
  if (frames_.size() >= kMaxCallLevels) error_at(o.column, "too many nested subroutine calls (at most 10)");
  Frame f;
  f.name = name;
  f.source = current_;
  f.pos = sources_[static_cast<std::size_t>(current_)].pos;
  f.line = line_;
  f.column = o.column;
  f.call = {current_ == 0 ? std::string() : sources_[static_cast<std::size_t>(current_)].file, line_};
  for (int i = 0; i < 30; ++i) {
    f.saved[static_cast<std::size_t>(i)] = params_[static_cast<std::size_t>(i) + 1];
    params_[static_cast<std::size_t>(i) + 1] = i < static_cast<int>(o.args.size()) ? o.args[static_cast<std::size_t>(i)] : 0;
  }
  frames_.push_back(std::move(f));
  const auto it = labels_.find(name);
  if (it != labels_.end() && it->second.kind == OKind::sub) {
    jump_to(it->second);
    return;
  }
  // Not defined yet: a file NAME.ngc on the search path, else further on
  // in this file (a subroutine may follow the main program).
  open_subroutine_file(name);
  skipping_to_sub_ = name;
  skip_started_ = line_;
}

void Interpreter::open_subroutine_file(const std::string& name) {
  namespace fs = std::filesystem;
  std::vector<fs::path> dirs;
  const fs::path program(sources_[0].file);
  dirs.push_back(program.has_parent_path() ? program.parent_path() : fs::path("."));
  for (const std::string& d : options_.subroutine_path) dirs.emplace_back(d);
  for (const fs::path& dir : dirs) {
    std::error_code ec;
    const fs::path candidate = dir / (name + ".ngc");
    if (!fs::is_regular_file(candidate, ec)) continue;
    for (std::size_t k = 1; k < sources_.size(); ++k)
      if (fs::equivalent(sources_[k].file, candidate, ec)) {
        current_ = static_cast<int>(k);
        sources_[k].in->clear();
        sources_[k].in->seekg(0);
        sources_[k].moved_to(0);
        line_ = 0;
        return;
      }
    Source s;
    s.file = candidate.string();
    s.owned = std::make_unique<std::ifstream>(candidate, std::ios::binary);
    if (!*s.owned) error("cannot open the subroutine file " + s.file);
    s.in = s.owned.get();
    s.pos = 0;
    sources_.push_back(std::move(s));
    current_ = static_cast<int>(sources_.size()) - 1;
    line_ = 0;
    return;
  }
}

void Interpreter::do_return(const OStatement& o) {
  Frame f = std::move(frames_.back());
  frames_.pop_back();
  for (int i = 0; i < 30; ++i) params_[static_cast<std::size_t>(i) + 1] = f.saved[static_cast<std::size_t>(i)];
  return_value_ = o.value;
  skipping_o_.reset();
  skipping_to_sub_.reset();
  current_ = f.source;
  std::istream& in = *sources_[static_cast<std::size_t>(current_)].in;
  in.clear();
  in.seekg(f.pos);
  sources_[static_cast<std::size_t>(current_)].moved_to(f.pos);
  line_ = f.line;
  sub_name_ = frames_.empty() ? std::string() : frames_.back().name;
}

// ---- parameters -------------------------------------------------------------------------

void Interpreter::assign(const Assignment& a) {
  if (a.index > 0) {
    params_[static_cast<std::size_t>(a.index)] = a.value;
    return;
  }
  if (a.name[0] == '_') {
    if (predefined(a.name)) error_at(a.column, "#<" + a.name + "> is read-only");
    globals_[a.name] = a.value;
    return;
  }
  (frames_.empty() ? top_locals_ : frames_.back().locals)[a.name] = a.value;
}

std::optional<double> Interpreter::named(const std::string& name) const {
  if (name[0] == '_') {
    if (const auto v = predefined(name)) return v;
    const auto it = globals_.find(name);
    if (it == globals_.end()) return std::nullopt;
    return it->second;
  }
  const auto& locals = frames_.empty() ? top_locals_ : frames_.back().locals;
  const auto it = locals.find(name);
  if (it != locals.end()) return it->second;
  // LinuxCNC does not require a named parameter to be defined where a
  // subroutine is being defined (its endsub's value, read there).
  if (defining_sub_ && frames_.empty()) return 0.0;
  return std::nullopt;
}

}  // namespace ivm::gcode::detail
