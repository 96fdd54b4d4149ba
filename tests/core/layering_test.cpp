// The layering of docs/architecture.md, checked against every #include of include/, apps/ and examples/.
// The tables "Core modules" and "Program layers" are the input: a unit may include itself and
// the units its last column names (in backticks), nothing else.
#include <catch2/catch.hpp>

#include <algorithm>
#include <filesystem>
#include <fstream>
#include <map>
#include <regex>
#include <set>
#include <sstream>
#include <string>
#include <vector>

#include "clutterest_test/paths.hpp"

namespace {

namespace fs = std::filesystem;

struct Unit {
  std::string name;
  std::vector<std::string> folders;  // repository-relative prefixes, ending in '/'
  std::set<std::string> allowed;
};

struct SourceFile {
  std::string path;  // repository-relative
  std::string text;
};

std::string read_text(const fs::path& p) {
  std::ifstream in(p, std::ios::binary);
  REQUIRE(in.good());
  std::ostringstream s;
  s << in.rdbuf();
  return s.str();
}

std::vector<std::string> backticked(const std::string& cell) {
  std::vector<std::string> out;
  static const std::regex tick("`([^`]+)`");
  for (auto it = std::sregex_iterator(cell.begin(), cell.end(), tick); it != std::sregex_iterator(); ++it)
    out.push_back((*it)[1].str());
  return out;
}

std::vector<std::string> cells_of(const std::string& row) {
  std::vector<std::string> cells;
  std::string cell;
  for (std::size_t i = 1; i < row.size(); ++i) {
    if (row[i] == '|') {
      cells.push_back(cell);
      cell.clear();
    } else {
      cell += row[i];
    }
  }
  return cells;
}

// Rows whose first cell is one backticked name: "`geometry/`" (a core module, in
// include/clutterest/) or "`clutterest_app`" (a program unit whose second cell names its folders).
std::vector<Unit> parse_layers(const std::string& markdown) {
  std::vector<Unit> units;
  std::istringstream in(markdown);
  for (std::string line; std::getline(in, line);) {
    if (line.rfind("| `", 0) != 0) continue;
    const std::vector<std::string> cells = cells_of(line);
    if (cells.size() != 3) continue;
    const std::vector<std::string> head = backticked(cells[0]);
    if (head.size() != 1) continue;
    Unit u;
    if (head[0].back() == '/') {
      u.name = head[0].substr(0, head[0].size() - 1);
      u.folders = {"include/clutterest/" + head[0]};
    } else {
      u.name = head[0];
      for (const std::string& f : backticked(cells[1]))
        if (f.back() == '/') u.folders.push_back(f);
      if (u.folders.empty()) continue;  // not a layer row
    }
    for (const std::string& a : backticked(cells[2])) u.allowed.insert(a);
    units.push_back(std::move(u));
  }
  return units;
}

const Unit* unit_of(const std::vector<Unit>& units, const std::string& path) {
  const Unit* best = nullptr;
  std::size_t best_len = 0;
  for (const Unit& u : units)
    for (const std::string& f : u.folders)
      if (path.rfind(f, 0) == 0 && f.size() > best_len) {
        best = &u;
        best_len = f.size();
      }
  return best;
}

// Every edge the tables do not allow, as "file: reason" lines.
std::vector<std::string> violations(const std::vector<SourceFile>& files, const std::vector<Unit>& units) {
  std::set<std::string> names;
  for (const Unit& u : units) names.insert(u.name);
  static const std::regex include_line(R"(^\s*#\s*include\s*([<"])([^>"]+)[>"])");
  std::vector<std::string> out;
  for (const SourceFile& f : files) {
    const Unit* from = unit_of(units, f.path);
    if (!from) continue;
    std::istringstream in(f.text);
    for (std::string line; std::getline(in, line);) {
      std::smatch m;
      if (!std::regex_search(line, m, include_line)) continue;
      const std::string target = m[2].str();
      std::string to;
      if (m[1].str() == "\"" && target.find('/') == std::string::npos) continue;  // same folder
      if (m[1].str() == "\"" && target.find("..") != std::string::npos) {
        out.push_back(f.path + ": '" + target + "' climbs out of its folder");
        continue;
      }
      if (target.rfind("clutterest/", 0) == 0) {
        const std::size_t slash = target.find('/', 11);
        to = slash == std::string::npos ? std::string("(top level)") : target.substr(11, slash - 11);
        if (!names.count(to)) {
          out.push_back(f.path + ": '" + target + "' is in no module of the table");
          continue;
        }
      } else if (const std::size_t slash = target.find('/');
                 slash != std::string::npos && names.count(target.substr(0, slash))) {
        to = target.substr(0, slash);  // clutterest_app/..., clutterest_bullet/..., ...
      } else {
        continue;  // a third-party or standard header
      }
      if (to != from->name && !from->allowed.count(to))
        out.push_back(f.path + ": " + from->name + " -> " + to + " ('" + target + "') is not in the table");
    }
  }
  return out;
}

// A cycle among the allowed edges, as "a -> b -> ... -> a", or "" when there is none.
std::string find_cycle(const std::vector<Unit>& units) {
  std::map<std::string, const Unit*> by_name;
  for (const Unit& u : units) by_name[u.name] = &u;
  std::map<std::string, int> state;  // 0 new, 1 on the stack, 2 done
  std::vector<std::string> stack;
  std::string cycle;
  auto visit = [&](auto&& self, const std::string& n) -> bool {
    state[n] = 1;
    stack.push_back(n);
    if (const auto it = by_name.find(n); it != by_name.end())
      for (const std::string& m : it->second->allowed) {
        if (!by_name.count(m) || m == n) continue;
        if (state[m] == 1) {
          const auto at = std::find(stack.begin(), stack.end(), m);
          for (auto s = at; s != stack.end(); ++s) cycle += *s + " -> ";
          cycle += m;
          return true;
        }
        if (state[m] == 0 && self(self, m)) return true;
      }
    stack.pop_back();
    state[n] = 2;
    return false;
  };
  for (const Unit& u : units)
    if (state[u.name] == 0 && visit(visit, u.name)) return cycle;
  return "";
}

std::vector<SourceFile> sources_under(const fs::path& root, const std::string& folder) {
  std::vector<SourceFile> files;
  for (const auto& e : fs::recursive_directory_iterator(root / folder)) {
    const std::string ext = e.path().extension().string();
    if (!e.is_regular_file() || (ext != ".hpp" && ext != ".cpp" && ext != ".h")) continue;
    files.push_back({fs::relative(e.path(), root).generic_string(), read_text(e.path())});
  }
  std::sort(files.begin(), files.end(), [](const SourceFile& a, const SourceFile& b) { return a.path < b.path; });
  return files;
}

std::string joined(const std::vector<std::string>& lines) {
  std::string s;
  for (const std::string& l : lines) s += l + "\n";
  return s;
}

const fs::path kRoot = CLUTTEREST_SOURCE_DIR;

}  // namespace

TEST_CASE("layering: the tables of docs/architecture.md cover every module and have no cycle", "[layering]") {
  const std::vector<Unit> units = parse_layers(read_text(kRoot / "docs/architecture.md"));
  std::set<std::string> names;
  for (const Unit& u : units) names.insert(u.name);
  for (const auto& e : fs::directory_iterator(kRoot / "include/clutterest"))
    if (e.is_directory()) CHECK(names.count(e.path().filename().string()) == 1);
  for (const char* program_unit : {"clutterest_app", "clutterest_bullet", "programs"})
    CHECK(names.count(program_unit) == 1);
  for (const Unit& u : units)
    for (const std::string& a : u.allowed) {
      INFO(u.name << " may include '" << a << "', which is no unit of the tables");
      CHECK(names.count(a) == 1);
    }
  const std::string cycle = find_cycle(units);
  INFO("cycle: " << cycle);
  CHECK(cycle.empty());
}

TEST_CASE("layering: every #include of include/, apps/ and examples/ is an edge the tables allow", "[layering]") {
  const std::vector<Unit> units = parse_layers(read_text(kRoot / "docs/architecture.md"));
  std::vector<SourceFile> files = sources_under(kRoot, "include");
  for (SourceFile& f : sources_under(kRoot, "examples")) files.push_back(std::move(f));
  for (SourceFile& f : sources_under(kRoot, "apps")) files.push_back(std::move(f));
  REQUIRE(files.size() > 100);
  for (const SourceFile& f : files) {
    INFO(f.path << " belongs to no unit of the tables");
    CHECK(unit_of(units, f.path) != nullptr);
  }
  const std::vector<std::string> bad = violations(files, units);
  INFO(joined(bad));
  CHECK(bad.empty());
}

TEST_CASE("layering: the check fails on an edge outside the table, a cycle and a climbing include", "[layering]") {
  const std::vector<Unit> units = parse_layers(read_text(kRoot / "docs/architecture.md"));
  const std::vector<SourceFile> injected = {
      {"include/clutterest/geometry/extra.hpp", "#include \"clutterest/explore/explorer.hpp\"\n"},
      {"include/clutterest/core/extra.hpp", "  #  include <clutterest/nn/layers.hpp>\n#include <Eigen/Core>\n"},
      {"include/clutterest/nn/extra.hpp", "#include \"../core/types.hpp\"\n#include \"local.hpp\"\n"},
      {"include/clutterest/sensing/extra.hpp", "#include \"clutterest/nowhere/x.hpp\"\n"},
      {"apps/common/src/extra.cpp", "#include \"clutterest_bullet/bullet_world.hpp\"\n"},
      {"apps/bullet/src/fine.cpp", "#include \"clutterest/explore/world.hpp\"\n#include <btBulletDynamicsCommon.h>\n"},
  };
  const std::vector<std::string> bad = violations(injected, units);
  INFO(joined(bad));
  REQUIRE(bad.size() == 5);
  CHECK(bad[0].find("geometry -> explore") != std::string::npos);
  CHECK(bad[1].find("core -> nn") != std::string::npos);
  CHECK(bad[2].find("climbs out") != std::string::npos);
  CHECK(bad[3].find("no module") != std::string::npos);
  CHECK(bad[4].find("clutterest_app -> clutterest_bullet") != std::string::npos);

  std::vector<Unit> cyclic = units;
  for (Unit& u : cyclic)
    if (u.name == "core") u.allowed.insert("explore");
  CHECK_FALSE(find_cycle(cyclic).empty());
}

// ctest (catch_discover_tests) cuts a test name at a ';' into entries that match no test case and
// pass without running anything: 30 cases were lost that way until 2026-12-23.
TEST_CASE("test names: none holds a semicolon, which would make ctest run nothing for it", "[layering]") {
  const std::regex name(R"re((TEST_CASE|TEMPLATE_TEST_CASE|SCENARIO)\s*\(\s*"([^"\\]|\\.)*;)re");
  const std::vector<SourceFile> files = sources_under(kRoot, "tests");
  REQUIRE(files.size() > 50);
  std::vector<std::string> bad;
  for (const SourceFile& f : files) {
    if (f.path == "tests/core/layering_test.cpp") continue;  // this file names the rule
    if (std::regex_search(f.text, name)) bad.push_back(f.path);
  }
  CHECK(joined(bad).empty());
  CHECK(std::regex_search(std::string("TEST_CASE(\"a; b\")"), name));  // the rule can fail
  CHECK_FALSE(std::regex_search(std::string("TEST_CASE(\"a, b\")"), name));
}
