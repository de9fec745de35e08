// A scenario that extends another (docs/scenario.md, "Extending a scenario"):
// `extends = "PATH"` (or an array of paths) at the top level names base
// files, relative to the folder of the file that names them. The result is the
// bases in the order written, each over the one before, with this document's
// keys written over them: tables merge key by key (recursively), any
// other value replaces the base's, and an array, an array of tables
// ([[controller]], [[plant.schedule]], …) included, replaces the base's whole.
// A base may extend another, up to kMaxExtendsDepth files; a cycle is refused.
// Nodes keep the file and line they were written at, so a message about a key
// of the base names the base file.
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>

#include "dcservo/io/config_error.hpp"
#include "dcservo/io/safe_text.hpp"
#include "dcservo/io/scenario_limits.hpp"
#include "scenario_toml.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

constexpr int kMaxExtendsDepth = 8;

toml::table parse_text(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name, int(e.source().begin.line), int(e.source().begin.column), "",
                      "TOML syntax error: " + std::string(e.description()));
  }
}

/// Writes `over`'s keys over `base` (moving the nodes, which keeps their source regions).
void merge_over(toml::table& base, toml::table&& over) {
  for (auto&& [key, node] : over) {
    toml::table* mine = base[key].as_table();
    if (mine != nullptr && node.is_table()) {
      merge_over(*mine, std::move(*node.as_table()));
      continue;
    }
    base.erase(key);
    base.insert(key, std::move(node));
  }
}

toml::table resolve(toml::table doc, const std::string& source_name, std::set<std::string>& chain, int depth);

/// One base named by `extends`, resolved in turn.
toml::table load_base(const toml::node& name, const std::string& source_name, std::set<std::string>& chain, int depth,
                      const toml::node& ext) {
  const auto fail = [&](const std::string& problem) -> ConfigError {
    return ConfigError(source_name, int(ext.source().begin.line), int(ext.source().begin.column), "extends", problem);
  };
  if (!name.is_string())
    throw fail("expected a string or an array of strings, the paths of the base scenarios (relative to this file's folder)");
  const std::string written = name.as_string()->get();
  if (written.empty()) throw fail("must not be empty (allowed: the path of a scenario file)");
  if (depth >= kMaxExtendsDepth)
    throw fail("too deep (allowed: at most " + std::to_string(kMaxExtendsDepth) + " files extending one another)");
  const fs::path path = (fs::path(source_name).parent_path() / written).lexically_normal();
  std::error_code ec;
  const fs::path canonical = fs::weakly_canonical(path, ec);
  const std::string key = ec ? path.string() : canonical.string();
  if (chain.count(key)) throw fail("'" + display_path(path) + "' extends this file again (a cycle)");
  try {
    check_scenario_file(path.string());
  } catch (const ConfigError& e) {
    throw fail("the base scenario " + display_path(path) + ": " + e.problem());
  }
  std::ifstream in(path, std::ios::binary);
  if (!in) throw fail("cannot open the base scenario " + display_path(path));
  std::ostringstream text;
  text << in.rdbuf();
  chain.insert(key);
  toml::table base = resolve(parse_text(text.str(), display_path(path)), display_path(path), chain, depth + 1);
  chain.erase(key);
  return base;
}

/// The bases in the order written, each over the one before, then `doc` over them.
toml::table resolve(toml::table doc, const std::string& source_name, std::set<std::string>& chain, int depth) {
  const toml::node* ext = doc.get("extends");
  if (ext == nullptr) return doc;
  toml::table merged;
  if (const toml::array* names = ext->as_array()) {
    if (names->empty())
      throw ConfigError(source_name, int(ext->source().begin.line), int(ext->source().begin.column), "extends",
                        "must not be empty (allowed: the path of a scenario file, or an array of them)");
    for (const toml::node& name : *names) merge_over(merged, load_base(name, source_name, chain, depth, *ext));
  } else {
    merged = load_base(*ext, source_name, chain, depth, *ext);
  }
  doc.erase("extends");
  merge_over(merged, std::move(doc));
  return merged;
}

}  // namespace

ScenarioDocument parse_scenario_toml(std::string_view text, const std::string& source_name) {
  ScenarioDocument d;
  d.root = parse_text(text, source_name);
  d.extended = d.root.contains("extends");
  if (!d.extended) return d;
  std::set<std::string> chain;
  std::error_code ec;
  const fs::path self = fs::weakly_canonical(fs::path(source_name), ec);
  if (!ec) chain.insert(self.string());
  d.root = resolve(std::move(d.root), source_name, chain, 0);
  return d;
}

std::string scenario_text(const ScenarioDocument& d, std::string_view written) {
  if (!d.extended) return std::string(written);
  std::ostringstream os;
  os << d.root;
  return os.str();
}

}  // namespace dcservo::io
