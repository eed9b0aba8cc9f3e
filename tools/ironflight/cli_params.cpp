// ironflight params [TYPE ...] — lists the parameters a component type
// declares, as its code declares them: each type is instantiated in a private
// context and configured with no overrides (components declare their
// parameters in on_configure), then Parameters::list() is printed. This is the
// source of docs/parameters.md's generated tables (scripts/render_docs.sh).
#include <cctype>
#include <iomanip>
#include <iostream>
#include <regex>
#include <sstream>

#include "cli.hpp"
#include "components.hpp"
#include "ironflight/framework/component_registry.hpp"

namespace ironflight::cli {

using namespace framework;

namespace {

const char* kDescription =
    "Configures each component type (default: every registered type) with no parameter\n"
    "overrides and prints the parameters it declared: name, type, default, range, description.\n"
    "Run it from the repository root (components load their default model files).";

// A scalar as written in a launch file: numbers in their shortest form
// (0.0002, not 0.00020000000000000001), sequences in flow style.
std::string scalarText(const YAML::Node& v) {
  const std::string raw = v.Scalar();
  if (raw == "true" || raw == "false") return raw;
  try {
    std::size_t used = 0;
    const double d = std::stod(raw, &used);
    if (used == raw.size()) {
      std::ostringstream s;
      s << std::setprecision(15) << d;
      return s.str();
    }
  } catch (const std::exception&) {}
  return raw.empty() ? "\"\"" : raw;
}

std::string valueText(const YAML::Node& v) {
  if (v.IsScalar()) return scalarText(v);
  if (v.IsSequence()) {
    std::string out = "[";
    for (std::size_t i = 0; i < v.size(); ++i) out += (i ? ", " : "") + valueText(v[i]);
    return out + "]";
  }
  if (!v.IsDefined() || v.IsNull()) return "\"\"";
  YAML::Emitter e;
  e << YAML::Flow << v;
  return e.c_str();
}

std::string rangeText(const std::optional<ParameterRange>& r) {
  if (!r) return "";
  std::ostringstream s;
  s << "[" << r->min << ", " << r->max << "]";
  return s.str();
}

// "[s] alpha ramp 0 -> 1" -> unit "s", meaning "alpha ramp 0 -> 1"; a unit in
// brackets further in ("output rate [Hz], node clock") is taken too. Bracket
// groups with ',' or ':' ([x,y,z,w], format strings) are not units.
std::pair<std::string, std::string> splitUnit(const std::string& description) {
  static const std::regex unit(R"(\[([A-Za-z0-9/^*()._ -]+)\])");
  std::smatch m;
  if (!std::regex_search(description, m, unit)) return {"", description};
  std::string meaning = description;
  if (m.position(0) == 0) {
    meaning = description.substr(static_cast<std::size_t>(m.length(0)));
    while (!meaning.empty() && (meaning[0] == ' ' || meaning[0] == ',' || meaning[0] == ';')) meaning.erase(0, 1);
  }
  return {m[1].str(), meaning};
}

std::string cell(std::string s) {
  std::string out;
  for (char c : s) out += c == '|' ? std::string("\\|") : std::string(1, c);
  return out;
}

}  // namespace

int paramsCommand(const std::vector<std::string>& argv) {
  auto app = makeApp("params", kDescription);
  std::vector<std::string> types;
  bool markdown = false, names = false;
  app->add_option("TYPE", types, "component types (e.g. demo/Talker)");
  auto* markdown_flag =
      app->add_flag("--markdown", markdown, "one table per type (the generated part of docs/parameters.md)");
  app->add_flag("--names", names, "one 'TYPE NAME' line per parameter")->excludes(markdown_flag);
  app->footer("Exit code: 1 when a type failed to configure (what it declared before is still listed).");
  if (!parse(*app, argv)) return 0;
  registerAllComponents();
  if (types.empty())
    for (const auto& [t, d] : ComponentRegistry::instance().types()) types.push_back(t);
  for (const auto& t : types)
    if (!ComponentRegistry::instance().has(t))
      throw UsageError("unknown component type '" + t + "' (see 'ironflight launch --list-components')");

  ContextOptions o = ContextOptions::fromEnvironment();
  o.participant_name = "ironflight_params";
  Context ctx(o);
  int rc = 0;
  for (const auto& type : types) {
    // What components log while configuring goes to stderr: stdout is the listing.
    std::streambuf* out = std::cout.rdbuf(std::cerr.rdbuf());
    DeclaredParameters declared;
    try {
      declared = declaredParameters(ctx, type);
    } catch (...) {
      std::cout.rdbuf(out);
      throw;
    }
    std::cout.rdbuf(out);
    if (!declared.error.empty()) {
      std::cerr << "ironflight params: " << type << ": configure failed: " << declared.error
                << " (listing what it declared before)\n";
      rc = 1;
    }
    const auto& list = declared.parameters;
    if (markdown) {
      std::cout << "### `" << type
                << "`\n\n| name | type | default | unit | range | meaning |\n|---|---|---|---|---|---|\n";
      for (const auto& d : list) {
        const auto [unit, meaning] = splitUnit(d.description);
        std::cout << "| `" << d.name << "` | " << d.type << " | `" << cell(valueText(d.value)) << "` | " << cell(unit)
                  << " | " << rangeText(d.range) << " | " << (meaning.empty() ? "-" : cell(meaning)) << " |\n";
      }
      std::cout << "\n";
    } else if (names) {
      for (const auto& d : list) std::cout << type << " " << d.name << "\n";
    } else {
      for (const auto& d : list)
        std::cout << type << "\t" << d.name << "\t" << d.type << "\t" << valueText(d.value) << "\t"
                  << rangeText(d.range) << "\t" << d.description << "\n";
    }
  }
  return rc;
}

}  // namespace ironflight::cli
