// Files and includes (parser/compiler.hpp): `include "path";` splices the
// statements of another file, relative to the including one, before the
// statements are compiled. Cycles, include depth beyond kMaxIncludeDepth,
// and files that are not regular or too large are errors at the include.
#include "parser/compiler.hpp"

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <utility>

namespace ivm::spec {

std::uint32_t add_file(Ast& ast, std::string name, std::string path, std::string text, int parent,
                       std::uint32_t parent_offset) {
  SourceFile f;
  f.name = std::move(name);
  f.path = std::move(path);
  f.text = std::move(text);
  f.parent = parent;
  f.parent_offset = parent_offset;
  index_lines(f);
  ast.files.push_back(std::move(f));
  const auto id = static_cast<std::uint32_t>(ast.files.size() - 1);
  prescan(ast, id);
  return id;
}

std::string canonical_key(const std::string& path) {
  std::error_code ec;
  const auto c = std::filesystem::weakly_canonical(std::filesystem::path(path), ec);
  return ec ? path : c.string();
}

void expand(Ast& ast, std::uint32_t file, int depth, std::vector<std::string>& chain, std::vector<Stmt>& out) {
  std::vector<Stmt> stmts = parse_file(ast, file);
  for (Stmt& s : stmts) {
    if (s.kind != StmtKind::Include) {
      out.push_back(std::move(s));
      continue;
    }
    const std::string rel(ast.text(s.file, s.name_begin, s.name_end));
    const std::uint32_t at = s.name_begin - 1;  // the opening quote
    if (rel.empty()) fail(ast, s.file, at, "empty file name in include");
    if (depth + 1 > kMaxIncludeDepth)
      fail(ast, s.file, at, "includes nested deeper than " + std::to_string(kMaxIncludeDepth));
    namespace fs = std::filesystem;
    fs::path p(rel);
    if (p.is_relative()) p = fs::path(ast.files[file].path).parent_path() / p;
    const std::string path = p.lexically_normal().string();
    const std::string key = canonical_key(path);
    for (const std::string& c : chain)
      if (c == key) fail(ast, s.file, at, "include cycle: '" + rel + "' is already being included");
    std::error_code ec;
    if (!fs::is_regular_file(p, ec)) {
      if (fs::exists(p, ec)) fail(ast, s.file, at, "cannot include '" + rel + "': not a regular file");
      fail(ast, s.file, at, "cannot open included file '" + rel + "' (" + path + ")");
    }
    if (fs::file_size(p, ec) > 0x3fffffffu) fail(ast, s.file, at, "cannot include '" + rel + "': file too large");
    std::ifstream in(p, std::ios::binary);
    if (!in) fail(ast, s.file, at, "cannot open included file '" + rel + "' (" + path + ")");
    std::stringstream ss;
    ss << in.rdbuf();
    const std::uint32_t id = add_file(ast, path, path, ss.str(), static_cast<int>(s.file), s.begin);
    chain.push_back(key);
    expand(ast, id, depth + 1, chain, out);
    chain.pop_back();
  }
}

}  // namespace ivm::spec
