// The README and docs/ cannot go stale: every pipeline they show validates, every command
// line of the README's tour and of its command-line synopsis uses only subcommands and
// options that `tipcast ... --help` lists, every file the tour names exists, and every
// relative link of the README and docs/ points at an existing file.
#include <cctype>
#include <regex>
#include <set>
#include <sstream>

#include "cli_util.hpp"

namespace cli_test {
namespace {

/// One fenced block of a Markdown file: its info string (```yaml -> "yaml"), its text and
/// the line of its opening fence.
struct Fence {
  std::string lang, text;
  int line = 0;
};

std::vector<Fence> fences(const std::string& markdown) {
  std::vector<Fence> out;
  bool inside = false;
  int n = 0;
  for (const auto& line : lines_of(markdown)) {
    ++n;
    if (line.rfind("```", 0) == 0) {
      if (!inside) {
        out.push_back({line.substr(3), "", n});
      }
      inside = !inside;
    } else if (inside) {
      out.back().text += line + "\n";
    }
  }
  EXPECT_FALSE(inside) << "a fenced block is not closed";
  return out;
}

/// The text of the section that starts at the heading `heading` (up to the next heading of
/// the same level), or "" when there is no such heading.
std::string section(const std::string& markdown, const std::string& heading) {
  const auto start = markdown.find("\n" + heading + "\n");
  if (start == std::string::npos) return "";
  const auto level = heading.substr(0, heading.find(' ') + 1);
  const auto end = markdown.find("\n" + level, start + heading.size() + 1);
  return markdown.substr(start, end == std::string::npos ? std::string::npos : end - start);
}

std::vector<fs::path> documentation_files() {
  std::vector<fs::path> files = {source_dir() / "README.md"};
  for (const auto& e : fs::recursive_directory_iterator(source_dir() / "docs")) {
    if (e.is_regular_file() && e.path().extension() == ".md") files.push_back(e.path());
  }
  std::sort(files.begin() + 1, files.end());
  return files;
}

std::string relative_name(const fs::path& p) { return fs::relative(p, source_dir()).string(); }

/// `tipcast WORDS... --help`, parsed: the subcommands it lists and the long options it
/// accepts (the first column of its Options section, e.g. "-h,--help" or "--set TEXT ...").
struct Help {
  std::set<std::string> subcommands, options;
};

const Help& help_of(const std::vector<std::string>& words) {
  static std::map<std::vector<std::string>, Help> cache;
  if (auto it = cache.find(words); it != cache.end()) return it->second;
  auto args = words;
  args.push_back("--help");
  const auto r = run_tipcast(args);
  EXPECT_EQ(r.exit_code, 0) << describe(r);
  Help h;
  std::string part;
  for (const auto& line : lines_of(r.out)) {
    if (line.empty()) continue;
    if (line[0] != ' ') {
      part = line;
      continue;
    }
    std::istringstream in(line);
    std::string first;
    in >> first;
    if (part.rfind("Subcommands:", 0) == 0 || part.rfind("SUBCOMMANDS:", 0) == 0) {
      h.subcommands.insert(first);
    } else if ((part.rfind("Options:", 0) == 0 || part.rfind("OPTIONS:", 0) == 0) && first.rfind('-', 0) == 0) {
      std::istringstream names(first);
      for (std::string name; std::getline(names, name, ',');) {
        if (name.rfind("--", 0) == 0) h.options.insert(name);
      }
    }
  }
  EXPECT_TRUE(h.options.count("--help")) << "cannot parse the options of `tipcast ... --help`:\n" << r.out;
  return cache.emplace(words, h).first->second;
}

std::string joined(const std::vector<std::string>& words) {
  std::string s = "tipcast";
  for (const auto& w : words) s += " " + w;
  return s;
}

/// The words of a shell command line up to a comment, a pipe, a redirection or a second
/// command; single and double quotes group words (no escapes: the README needs none).
std::vector<std::string> shell_words(const std::string& line) {
  std::vector<std::string> words;
  std::string word;
  bool in_word = false;
  char quote = 0;
  for (const char c : line) {
    if (quote) {
      if (c == quote) quote = 0;
      else word += c;
    } else if (c == '\'' || c == '"') {
      quote = c;
      in_word = true;
    } else if (c == ' ' || c == '\t') {
      if (in_word) words.push_back(word);
      word.clear();
      in_word = false;
    } else {
      if (!in_word && (c == '#' || c == '|' || c == '>' || c == '&' || c == ';')) return words;
      word += c;
      in_word = true;
    }
  }
  if (in_word) words.push_back(word);
  return words;
}

/// Checks one command line given as its words after the program name: the leading words
/// must be subcommands (as far as the help lists them), every `--option` one that the
/// innermost subcommand's help lists.
void check_command(const std::string& where, const std::vector<std::string>& words) {
  SCOPED_TRACE(where);
  std::vector<std::string> path;
  std::size_t i = 0;
  while (i < words.size() && help_of(path).subcommands.count(words[i])) path.push_back(words[i++]);
  ASSERT_FALSE(path.empty()) << "`" << joined(words) << "` names no subcommand that `tipcast --help` lists";
  const auto& options = help_of(path).options;
  for (; i < words.size(); ++i) {
    if (words[i].rfind("--", 0) != 0) continue;
    const auto name = words[i].substr(0, words[i].find('='));
    EXPECT_TRUE(options.count(name)) << "`" << joined(path) << " --help` does not list " << name;
  }
}

TEST(CliReadme, EveryPipelineShownInTheReadmeAndDocsValidates) {
  TempDir tmp;
  int pipelines = 0;
  for (const auto& file : documentation_files()) {
    for (const auto& f : fences(read_file(file))) {
      if (f.lang != "yaml" || !std::regex_search(f.text, std::regex("(^|\n)nodes:"))) continue;
      ++pipelines;
      const auto where = relative_name(file) + ":" + std::to_string(f.line);
      const fs::path yaml = tmp / ("pipeline" + std::to_string(pipelines) + ".yaml");
      write_file(yaml, f.text);
      const auto r = run_tipcast({"validate", yaml.string()});
      EXPECT_EQ(r.exit_code, 0) << "the pipeline at " << where << " does not validate\n" << describe(r);
    }
  }
  // The README's own example must be among them.
  EXPECT_GE(pipelines, 1);
  bool readme_has_one = false;
  for (const auto& f : fences(read_file(source_dir() / "README.md"))) {
    readme_has_one = readme_has_one || (f.lang == "yaml" && f.text.find("\nnodes:") != std::string::npos);
  }
  EXPECT_TRUE(readme_has_one) << "the README shows no pipeline";
}

TEST(CliReadme, TourCommandsUseOnlyListedSubcommandsAndOptions) {
  const auto readme = read_file(source_dir() / "README.md");
  const auto tour = section(readme, "## A five-minute tour");
  ASSERT_FALSE(tour.empty()) << "README.md has no section '## A five-minute tour'";
  int commands = 0;
  for (const auto& f : fences(tour)) {
    for (const auto& line : lines_of(f.text)) {
      auto words = shell_words(line);
      if (words.empty() || (words[0] != "tipcast" && words[0] != "build/bin/tipcast")) continue;
      ++commands;
      words.erase(words.begin());
      check_command("README tour: " + line, words);
      // The files it names (the tour runs from the top of the tree) exist.
      for (const auto& w : words) {
        if (w.rfind("--", 0) == 0 || !std::regex_search(w, std::regex("\\.(yaml|csv)$"))) continue;
        EXPECT_TRUE(fs::exists(source_dir() / w)) << "README tour: " << line << ": no file " << w;
      }
    }
  }
  // Run, dashboard and EKF type, record, replay, sweep: at least one command each.
  EXPECT_GE(commands, 5) << tour;
}

/// The working directory of this process for one scope (the spawned tipcast inherits it).
class ChangeDirectory {
 public:
  explicit ChangeDirectory(const fs::path& dir) : before_(fs::current_path()) { fs::current_path(dir); }
  ~ChangeDirectory() { fs::current_path(before_); }
  ChangeDirectory(const ChangeDirectory&) = delete;
  ChangeDirectory& operator=(const ChangeDirectory&) = delete;

 private:
  fs::path before_;
};

TEST(CliReadme, TourCommandsRunAsWritten) {
  // Each tour command in order, from a directory laid out like the top of the tree
  // (`pipelines` and `build` linked), so that the record step's `rec` is what the replay
  // step reads. Shortened to 0.5 s of simulated time on the fast clock, without the server.
  const auto tour = section(read_file(source_dir() / "README.md"), "## A five-minute tour");
  ASSERT_FALSE(tour.empty());
  TempDir tmp;
  fs::create_directory_symlink(source_dir() / "pipelines", tmp / "pipelines");
  fs::create_directory_symlink(build_dir(), tmp / "build");
  ChangeDirectory cd(tmp.path());
  int ran = 0;
  for (const auto& f : fences(tour)) {
    for (const auto& line : lines_of(f.text)) {
      auto words = shell_words(line);
      if (words.empty() || (words[0] != "tipcast" && words[0] != "build/bin/tipcast")) continue;
      words.erase(words.begin());
      const auto has = [&](const std::string& flag) { return std::find(words.begin(), words.end(), flag) != words.end(); };
      if (words.empty() || (words[0] != "run" && words[0] != "sweep")) continue;
      for (const std::string flag : {"--fast", "--quiet"}) {
        if (!has(flag)) words.push_back(flag);
      }
      if (words[0] == "run" && !has("--no-server")) words.push_back("--no-server");
      words.insert(words.end(), {"--duration", "0.5"});
      ++ran;
      const auto r = run_tipcast(words);
      EXPECT_EQ(r.exit_code, 0) << "README tour: " << line << "\n" << describe(r);
    }
  }
  EXPECT_GE(ran, 5);
}

TEST(CliReadme, CommandLineSynopsisUsesOnlyListedSubcommandsAndOptions) {
  const auto readme = read_file(source_dir() / "README.md");
  const auto synopsis = section(readme, "## Command line");
  ASSERT_FALSE(synopsis.empty()) << "README.md has no section '## Command line'";
  const auto blocks = fences(synopsis);
  ASSERT_FALSE(blocks.empty());
  // One command per line; an indented line continues the one before.
  std::vector<std::string> commands;
  for (const auto& line : lines_of(blocks.front().text)) {
    if (line.rfind("tipcast ", 0) == 0) commands.push_back(line.substr(8));
    else if (!commands.empty() && !line.empty() && line[0] == ' ') commands.back() += " " + line;
  }
  ASSERT_GE(commands.size(), 5u) << blocks.front().text;
  for (const auto& c : commands) {
    // Subcommands first (lower-case words), then every --option anywhere on the line.
    std::vector<std::string> words;
    std::istringstream in(c);
    for (std::string w; in >> w && std::regex_match(w, std::regex("[a-z]+"));) words.push_back(w);
    const std::regex option("--[a-z][a-z0-9-]*");
    for (std::sregex_iterator it(c.begin(), c.end(), option), end; it != end; ++it) {
      words.push_back(it->str());
    }
    check_command("README synopsis: tipcast " + c, words);
  }
}

TEST(CliReadme, EveryRelativeLinkPointsAtAnExistingFile) {
  // [text](target) and [text](target#anchor); absolute URLs and in-page anchors are skipped.
  const std::regex link(R"(\]\(([^)\s]+)\))");
  int links = 0;
  for (const auto& file : documentation_files()) {
    const auto text = read_file(file);
    int n = 0;
    for (const auto& line : lines_of(text)) {
      ++n;
      for (std::sregex_iterator it(line.begin(), line.end(), link), end; it != end; ++it) {
        std::string target = (*it)[1];
        if (target.find("://") != std::string::npos || target.rfind("mailto:", 0) == 0 || target[0] == '#') continue;
        target = target.substr(0, target.find('#'));
        ++links;
        EXPECT_TRUE(fs::exists(file.parent_path() / target))
            << relative_name(file) << ":" << n << ": link to " << target << " names no file";
      }
    }
  }
  EXPECT_GE(links, 10);
}

TEST(CliReadme, ReadmeStaysShort) {
  // Issue 16: the README is for users; development history belongs in docs/development.md.
  const auto lines = lines_of(read_file(source_dir() / "README.md"));
  EXPECT_LE(lines.size(), 200u) << "README.md has " << lines.size() << " lines: move reference material into docs/";
}

/// GitHub's anchor of a Markdown heading: lower case; letters, digits, '_' and '-' kept,
/// spaces turned into '-', everything else (backticks, dots, apostrophes, brackets) dropped.
std::string heading_anchor(const std::string& heading) {
  std::string out;
  for (const unsigned char c : heading) {
    if (std::isalnum(c) || c == '_' || c == '-') out += static_cast<char>(std::tolower(c));
    else if (c == ' ') out += '-';
  }
  return out;
}

std::set<std::string> anchors_of(const fs::path& markdown) {
  std::set<std::string> out;
  for (const auto& line : lines_of(read_file(markdown))) {
    const auto text = line.find_first_not_of('#');
    if (line.rfind('#', 0) == 0 && text != std::string::npos && line[text] == ' ') {
      out.insert(heading_anchor(line.substr(text + 1)));
    }
  }
  return out;
}

TEST(CliReadme, SourcesCiteTheDocsByExistingHeadings) {
  // Issue 18: code comments cite a page of docs/ and one of its headings, not an outside document.
  const std::regex cite(R"(docs/([A-Za-z0-9_.-]+\.md)#([A-Za-z0-9_-]+))");
  const std::string outside = std::string("contract") + " section";  // not itself a hit
  int citations = 0;
  for (const char* dir : {"core", "cli", "plugins", "server/src", "server/include", "server/web/src", "tests",
                          "pipelines", "cmake"}) {
    if (!fs::exists(source_dir() / dir)) continue;
    for (const auto& e : fs::recursive_directory_iterator(source_dir() / dir)) {
      const auto ext = e.path().extension().string();
      if (!e.is_regular_file() || (ext != ".cpp" && ext != ".hpp" && ext != ".yaml" && ext != ".txt" &&
                                   ext != ".js" && ext != ".mjs" && ext != ".cmake")) {
        continue;
      }
      const auto text = read_file(e.path());
      EXPECT_EQ(text.find(outside), std::string::npos) << relative_name(e.path()) << " cites the outside contract";
      for (std::sregex_iterator it(text.begin(), text.end(), cite), end; it != end; ++it) {
        ++citations;
        const fs::path page = source_dir() / "docs" / (*it)[1].str();
        ASSERT_TRUE(fs::exists(page)) << relative_name(e.path()) << ": " << it->str() << " names no page";
        EXPECT_TRUE(anchors_of(page).count((*it)[2].str()))
            << relative_name(e.path()) << ": " << it->str() << " names no heading of " << relative_name(page);
      }
    }
  }
  EXPECT_GE(citations, 20);
}

}  // namespace
}  // namespace cli_test
