// A scenario that extends others (docs/scenario.md, "Extending a scenario"):
// `extends = "PATH"` or an array of paths at the top level names base files,
// relative to the folder of the file that names them.
//
// The files form a graph; it is linearised depth first, bases before the file
// that names them, in the order written, and a file reached twice (two bases
// with a common ancestor) is merged once, at its first place. The documents
// are then written over one another in that order: tables merge key by key
// (recursively), an inline table (`reference = { type = "step" }`) replaces
// the table whole, and any other value replaces the earlier one: an array,
// an array of tables ([[controller]], [[plant.schedule]], …) included.
// At most kMaxExtendsDepth levels of `extends`; a cycle is refused.
// Nodes are moved, never copied, so they keep the file and line they were
// written at, and a message about a key of a base names the base file.
#include <filesystem>
#include <set>
#include <sstream>
#include <vector>

#include "dcservo/os/config_error.hpp"
#include "dcservo/os/safe_text.hpp"
#include "scenario/scenario_toml.hpp"

namespace dcservo::io {

namespace fs = std::filesystem;

namespace {

toml::table parse_text(std::string_view text, const std::string& source_name) {
  try {
    return toml::parse(text, source_name);
  } catch (const toml::parse_error& e) {
    throw ConfigError(source_name, int(e.source().begin.line), int(e.source().begin.column), "",
                      "TOML syntax error: " + std::string(e.description()));
  }
}

/// Writes `over`'s keys over `base`.
void merge_over(toml::table& base, toml::table&& over) {
  for (auto&& [key, node] : over) {
    toml::table* mine = base[key].as_table();
    const toml::table* theirs = node.as_table();
    if (mine != nullptr && theirs != nullptr && !theirs->is_inline()) {
      merge_over(*mine, std::move(*node.as_table()));
      continue;
    }
    base.erase(key);
    base.insert(key, std::move(node));
  }
}

std::string identity(const fs::path& p) {
  std::error_code ec;
  const fs::path c = fs::weakly_canonical(p, ec);
  return ec ? p.lexically_normal().string() : c.string();
}

/// The files of the graph in merge order, each document without its `extends`.
class Linearisation {
 public:
  std::vector<toml::table> documents;

  /// `doc` is the file at `location` (shown as `shown`); `depth` levels of extends above it.
  void add(toml::table doc, const fs::path& location, const std::string& shown, int depth) {
    const std::string id = identity(location);
    chain_.push_back(id);
    if (const toml::node* ext = doc.get("extends")) {
      const auto fail = [&](const std::string& problem) {
        return ConfigError(shown, int(ext->source().begin.line), int(ext->source().begin.column), "extends", problem);
      };
      std::vector<const toml::node*> names;
      if (const toml::array* list = ext->as_array()) {
        if (list->empty()) throw fail("must not be empty (allowed: the path of a scenario file, or an array of them)");
        for (const toml::node& n : *list) names.push_back(&n);
      } else {
        names.push_back(ext);
      }
      for (const toml::node* name : names) add_base(*name, location, depth, fail);
      doc.erase("extends");
    }
    chain_.pop_back();
    if (done_.insert(id).second) documents.push_back(std::move(doc));
  }

 private:
  template <typename Fail>
  void add_base(const toml::node& name, const fs::path& location, int depth, const Fail& fail) {
    if (!name.is_string())
      throw fail("expected a string or an array of strings, the paths of the base scenarios (relative to this file's folder)");
    const std::string written = name.as_string()->get();
    if (written.empty()) throw fail("must not be empty (allowed: the path of a scenario file)");
    if (depth >= kMaxExtendsDepth)
      throw fail("too deep (allowed: at most " + std::to_string(kMaxExtendsDepth) + " levels of extends)");
    const fs::path path = (location.parent_path() / fs::path(written)).lexically_normal();
    const std::string shown = display_path(path);
    const std::string id = identity(path);
    for (std::size_t n = 0; n < chain_.size(); ++n)
      if (chain_[n] == id) {
        std::string cycle;
        for (std::size_t m = n; m < chain_.size(); ++m) cycle += display_path(fs::path(chain_[m]).filename()) + " → ";
        throw fail("'" + shown + "' is already being extended (a cycle: " + cycle + display_path(path.filename()) + ")");
      }
    if (done_.count(id)) return;  // a common ancestor, merged once at its first place
    std::string text;
    try {
      text = read_scenario_file(path);
    } catch (const ConfigError& e) {
      throw fail("the base scenario " + shown + ": " + e.problem());
    }
    add(parse_text(text, shown), path, shown, depth + 1);
  }

  std::vector<std::string> chain_;  // the files being resolved, outermost first
  std::set<std::string> done_;
};

}  // namespace

ScenarioDocument parse_scenario_toml(std::string_view text, const std::string& source_name,
                                     const std::filesystem::path& location, ExtendsPolicy policy) {
  ScenarioDocument d;
  d.root = parse_text(text, source_name);
  const toml::node* ext = d.root.get("extends");
  if (ext == nullptr) return d;
  if (policy == ExtendsPolicy::refuse)
    throw ConfigError(source_name, int(ext->source().begin.line), int(ext->source().begin.column), "extends",
                      "not allowed here: this scenario must stand alone");
  d.extended = true;
  Linearisation files;
  files.add(std::move(d.root), location, source_name, 0);
  d.root = toml::table{};
  for (toml::table& doc : files.documents) merge_over(d.root, std::move(doc));
  return d;
}

std::string scenario_text(const ScenarioDocument& d, std::string_view written) {
  if (!d.extended) return std::string(written);
  std::ostringstream os;
  os << d.root;
  return os.str();
}

}  // namespace dcservo::io
