// Every repository path a document names exists: README.md, CONTRIBUTING.md and every other
// Markdown file of the tree, and the comment header of each launch/*.textproto.
//
// What counts as a path (doc_paths.h says it once, CONTRIBUTING.md repeats it for writers):
// - text in backquotes outside a fenced block (a fenced block shows commands and their output,
//   whose paths a run makes), without whitespace, not a URL, not a placeholder (<...>, $VAR, ...);
// - with a '/' and a first segment that is a top-level entry of the source tree (apps/, docs/,
//   tests/, README.md ...), except build/ and runs/, which hold what a build or a run produces;
//   a bare file name (`dds.h`) is read relative to a folder the text gives and is not checked;
// - a trailing #anchor or :line[:col] is dropped, one {a,b} group is expanded, and a '*' in the last
//   segment must match at least one entry;
// and every relative Markdown link target [text](target) exists beside its document.
#include <gtest/gtest.h>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <set>
#include <sstream>
#include <string>
#include <vector>

namespace fs = std::filesystem;

namespace {

// One name a document gives that does not exist.
struct Missing {
  std::string doc;
  int line;
  std::string path;
};

// Whether name matches a pattern with '*' wildcards.
bool wildcard(const std::string& pattern, const std::string& name) {
  size_t p = 0, n = 0, star = std::string::npos, mark = 0;
  while (n < name.size()) {
    if (p < pattern.size() && pattern[p] == name[n]) {
      ++p, ++n;
    } else if (p < pattern.size() && pattern[p] == '*') {
      star = p++, mark = n;
    } else if (star != std::string::npos) {
      p = star + 1, n = ++mark;
    } else {
      return false;
    }
  }
  while (p < pattern.size() && pattern[p] == '*') ++p;
  return p == pattern.size();
}

// Whether the path (relative to base, '*' allowed in its last segment) names an entry.
bool exists(const fs::path& base, const std::string& rel) {
  std::string r = rel;
  while (r.size() > 1 && r.back() == '/') r.pop_back();
  if (r.find('*') == std::string::npos) return fs::exists(base / r);
  const auto slash = r.rfind('/');
  const fs::path dir = base / (slash == std::string::npos ? "" : r.substr(0, slash));
  const std::string leaf = slash == std::string::npos ? r : r.substr(slash + 1);
  if (leaf.find('*') == std::string::npos || !fs::is_directory(dir)) return false;
  for (const auto& e : fs::directory_iterator(dir))
    if (wildcard(leaf, e.path().filename().string())) return true;
  return false;
}

// The paths one code span stands for ({a,b} expanded), or none when it is not a repository path.
std::vector<std::string> span_paths(std::string t, const std::set<std::string>& top) {
  if (t.empty() || t.find_first_of(" \t") != std::string::npos) return {};
  if (t.find("://") != std::string::npos) return {};
  for (const char* p : {"<", ">", "$", "...", "\xE2\x80\xA6", "=", "@", "'", "\""})
    if (t.find(p) != std::string::npos) return {};
  if (t.rfind("./", 0) == 0) t = t.substr(2);
  if (const auto h = t.find('#'); h != std::string::npos) t = t.substr(0, h);
  // file:line[:col]
  while (true) {
    const auto c = t.rfind(':');
    if (c == std::string::npos || c + 1 == t.size() ||
        !std::all_of(t.begin() + static_cast<long>(c) + 1, t.end(), ::isdigit))
      break;
    t = t.substr(0, c);
  }
  const auto slash = t.find('/');
  if (slash == std::string::npos || slash == 0) return {};
  const std::string first = t.substr(0, slash);
  if (first == "build" || first == "runs" || !top.count(first)) return {};
  const auto open = t.find('{');
  const auto close = t.find('}');
  if (open == std::string::npos || close == std::string::npos || close < open) return {t};
  std::vector<std::string> out;
  std::stringstream alts(t.substr(open + 1, close - open - 1));
  for (std::string a; std::getline(alts, a, ',');)
    out.push_back(t.substr(0, open) + a + t.substr(close + 1));
  return out;
}

// The code spans of one line of Markdown (`x`, ``x``).
std::vector<std::string> code_spans(const std::string& line) {
  std::vector<std::string> out;
  size_t i = 0;
  while ((i = line.find('`', i)) != std::string::npos) {
    size_t run = 0;
    while (i + run < line.size() && line[i + run] == '`') ++run;
    const std::string fence(run, '`');
    const auto end = line.find(fence, i + run);
    if (end == std::string::npos) break;
    std::string s = line.substr(i + run, end - i - run);
    const auto b = s.find_first_not_of(' ');
    const auto e = s.find_last_not_of(' ');
    out.push_back(b == std::string::npos ? "" : s.substr(b, e - b + 1));
    i = end + run;
  }
  return out;
}

// The relative link targets of one line of Markdown: [text](target).
std::vector<std::string> link_targets(const std::string& line) {
  std::vector<std::string> out;
  for (size_t i = 0; (i = line.find("](", i)) != std::string::npos; i += 2) {
    const auto end = line.find(')', i + 2);
    if (end == std::string::npos) break;
    std::string t = line.substr(i + 2, end - i - 2);
    if (const auto h = t.find('#'); h != std::string::npos) t = t.substr(0, h);
    if (t.empty() || t.find("://") != std::string::npos || t.rfind("mailto:", 0) == 0 ||
        t.find(' ') != std::string::npos)
      continue;
    out.push_back(t);
  }
  return out;
}

// Top-level entries of the source tree.
std::set<std::string> top_level(const fs::path& root) {
  std::set<std::string> top;
  for (const auto& e : fs::directory_iterator(root)) top.insert(e.path().filename().string());
  return top;
}

// Checks one document's text (rel: its path relative to root); a launch file's comment lines only.
std::vector<Missing> check_text(const fs::path& root, const std::string& rel, const std::string& text) {
  const auto top = top_level(root);
  const bool markdown = fs::path(rel).extension() == ".md";
  const fs::path doc_dir = (root / rel).parent_path();
  std::vector<Missing> missing;
  std::istringstream in(text);
  bool fenced = false;
  int n = 0;
  for (std::string line; std::getline(in, line);) {
    ++n;
    const auto first = line.find_first_not_of(" \t");
    if (markdown && first != std::string::npos && line.compare(first, 3, "```") == 0) {
      fenced = !fenced;
      continue;
    }
    if (fenced) continue;
    if (!markdown && (first == std::string::npos || line[first] != '#')) continue;
    for (const auto& span : code_spans(line))
      for (const auto& p : span_paths(span, top))
        if (!exists(root, p)) missing.push_back({rel, n, p});
    if (markdown)
      for (const auto& t : link_targets(line))
        if (!exists(doc_dir, t)) missing.push_back({rel, n, t});
  }
  return missing;
}

// The documents of the tree: every *.md (build*, runs, node_modules and hidden folders skipped) and
// launch/*.textproto, relative to root.
std::vector<std::string> documents(const fs::path& root) {
  std::vector<std::string> docs;
  auto it = fs::recursive_directory_iterator(root);
  for (; it != fs::recursive_directory_iterator(); ++it) {
    const std::string name = it->path().filename().string();
    if (it->is_directory()) {
      if (name.rfind("build", 0) == 0 || name == "runs" || name == "node_modules" || name[0] == '.')
        it.disable_recursion_pending();
      continue;
    }
    const std::string rel = fs::relative(it->path(), root).string();
    if (it->path().extension() == ".md" || (rel.rfind("launch/", 0) == 0 && it->path().extension() == ".textproto"))
      docs.push_back(rel);
  }
  std::sort(docs.begin(), docs.end());
  return docs;
}

std::string read(const fs::path& p) {
  std::ifstream f(p);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

const fs::path kRoot = FORESIGHT_SOURCE_DIR;

TEST(DocPaths, EveryNamedPathExists) {
  const auto docs = documents(kRoot);
  ASSERT_GE(docs.size(), 5u) << "found too few documents under " << kRoot;
  for (const char* d : {"README.md", "CONTRIBUTING.md", "docs/design.md", "docs/benchmarks.md"})
    EXPECT_NE(std::find(docs.begin(), docs.end(), d), docs.end()) << d << " not found";
  size_t checked = 0;
  std::ostringstream report;
  for (const auto& d : docs) {
    for (const auto& m : check_text(kRoot, d, read(kRoot / d)))
      report << m.doc << ":" << m.line << ": `" << m.path << "` does not exist\n";
    ++checked;
  }
  EXPECT_EQ(report.str(), "") << "of " << checked << " documents";
}

// The check itself: a document naming a path that does not exist is reported with its line.
TEST(DocPaths, ReportsAMissingPath) {
  const std::string text =
      "See `components/core/config.h` and `docs/design.md#6-measures-of-a-run`.\n"
      "The recorder is in `components/mcap.cpp` and `recording/nowhere.{h,cpp}`.\n"
      "```sh\nforesight run --out `tests/not_here/`\n```\n"
      "Not paths: `runs/thesis/measures.json`, `build/bin/foresight`, `DIR/run.mcap`, `dds.h`,\n"
      "`tests/<folder>/`, `https://example.org/x`, `--out DIR`.\n"
      "Globs: `tests/golden/*.mcap` exists, `tests/golden/*.nothing` does not.\n"
      "A link: [design](docs/design.md), [gone](docs/gone.md#x), [web](https://example.org).\n";
  const auto missing = check_text(kRoot, "README.md", text);
  std::vector<std::string> got;
  for (const auto& m : missing) got.push_back(std::to_string(m.line) + " " + m.path);
  const std::vector<std::string> want = {"2 components/mcap.cpp", "2 recording/nowhere.h", "2 recording/nowhere.cpp",
                                         "8 tests/golden/*.nothing", "9 docs/gone.md"};
  EXPECT_EQ(got, want);
}

// A launch file's header is checked, its settings are not.
TEST(DocPaths, LaunchFileHeaderOnly) {
  const std::string text =
      "# Put this beside `apps/missing_cmd.cpp`.\n"
      "component { kind: \"plant\" config: `plant/absent.textproto` }\n";
  const auto missing = check_text(kRoot, "launch/example.textproto", text);
  ASSERT_EQ(missing.size(), 1u);
  EXPECT_EQ(missing[0].line, 1);
  EXPECT_EQ(missing[0].path, "apps/missing_cmd.cpp");
}

}  // namespace
