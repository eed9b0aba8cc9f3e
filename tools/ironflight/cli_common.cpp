#include <unistd.h>

#include <iostream>
#include <sstream>
#include <thread>

#include "cli.hpp"

namespace ironflight::cli {

namespace {

// The help layout of every verb: "usage:" lines first (one per subcommand), the
// description indented below, then the arguments and options.
class HelpFormatter : public CLI::Formatter {
 public:
  HelpFormatter() {
    label("Usage", "usage");
    label("OPTIONS", "OPTIONS");
    column_width(28);
  }

  std::string make_usage(const CLI::App* app, std::string name) const override {
    const auto subs =
        app->get_subcommands([](const CLI::App* s) { return !s->get_disabled() && !s->get_name().empty(); });
    if (subs.empty()) return "usage: " + usageLine(app, name) + "\n";
    std::string out;
    for (const CLI::App* s : subs)
      out += (out.empty() ? "usage: " : "       ") + usageLine(s, name + " " + s->get_name()) + "\n";
    return out;
  }

  std::string make_description(const CLI::App* app) const override {
    std::istringstream in(app->get_description());
    std::string out, line;
    while (std::getline(in, line)) out += (line.empty() ? "" : "  " + line) + "\n";
    return out;
  }

  std::string make_help(const CLI::App* app, std::string name, CLI::AppFormatMode mode) const override {
    if (mode == CLI::AppFormatMode::Sub) return make_expanded(app);
    std::string body = make_usage(app, name) + make_description(app) + make_positionals(app) + make_groups(app, mode) +
                       make_subcommands(app, mode);
    while (body.size() > 1 && body[body.size() - 1] == '\n' && body[body.size() - 2] == '\n') body.pop_back();
    const std::string footer = make_footer(app);
    return body + (footer.empty() ? "" : "\n" + footer);
  }

 private:
  std::string usageLine(const CLI::App* app, const std::string& name) const {
    std::string out = name;
    const auto options = app->get_options([app](const CLI::Option* o) {
      return o->nonpositional() && o != app->get_help_ptr() && o != app->get_help_all_ptr() && !o->get_group().empty();
    });
    if (!options.empty()) out += " [OPTIONS]";
    for (const CLI::Option* p : app->get_options([](const CLI::Option* o) { return o->get_positional(); }))
      out += " " + make_option_usage(p);
    if (!app->get_subcommands([](const CLI::App*) { return true; }).empty()) out += " SUBCOMMAND";
    return out;
  }
};

CLI::Validator numberAtLeastZero(bool strictly) {
  return CLI::Validator(
      [strictly](std::string& text) -> std::string {
        double v = 0;
        try {
          std::size_t used = 0;
          v = std::stod(text, &used);
          if (used != text.size()) return "'" + text + "' is not a number";
        } catch (const std::exception&) {
          return "'" + text + "' is not a number";
        }
        if (strictly ? !(v > 0) : !(v >= 0)) return "'" + text + "' must be " + (strictly ? "> 0" : ">= 0");
        return "";
      },
      strictly ? "POSITIVE" : "NONNEGATIVE");
}

std::string stripProgram(const std::string& name) {
  const std::string program = "ironflight ";
  return name.rfind(program, 0) == 0 ? name.substr(program.size()) : name;
}

}  // namespace

std::unique_ptr<CLI::App> makeApp(const std::string& verb, const std::string& description) {
  auto app = std::make_unique<CLI::App>(description, "ironflight " + verb);
  app->formatter(std::make_shared<HelpFormatter>());
  app->option_defaults()->always_capture_default();
  return app;
}

CLI::Validator nonNegative() { return numberAtLeastZero(false); }
CLI::Validator positive() { return numberAtLeastZero(true); }

std::string commandPath(const CLI::App& app) {
  const CLI::App* a = &app;
  std::string path = stripProgram(a->get_name());
  for (;;) {
    const auto chosen = a->get_subcommands();
    if (chosen.empty()) return path;
    a = chosen.front();
    path += " " + a->get_name();
  }
}

bool parse(CLI::App& app, const std::vector<std::string>& args) {
  std::vector<std::string> reversed(args.rbegin(), args.rend());  // CLI11 takes its vector last-first
  try {
    app.parse(reversed);
    return true;
  } catch (const CLI::CallForHelp&) {
    std::cout << app.help();  // the help of the subcommand asked about
    return false;
  } catch (const CLI::CallForAllHelp&) {
    std::cout << app.help("", CLI::AppFormatMode::All);
    return false;
  } catch (const CLI::ParseError& e) {
    throw UsageError(e.what(), commandPath(app));
  }
}

framework::ContextOptions cliContextOptions() {
  framework::ContextOptions o = framework::ContextOptions::fromEnvironment();
  o.participant_name = "ironflight_cli";
  return o;
}

std::string cliNodeName() { return "_ironflight_cli_" + std::to_string(::getpid()); }

void waitForGraph(framework::Context& ctx, std::chrono::milliseconds limit) {
  // Discovery by unicast probes answers within a few hundred ms on loopback;
  // stop once nodes and topics have not changed for 500 ms, after at least
  // 1.2 s (a graph seen as empty too early would be a wrong answer).
  const auto start = std::chrono::steady_clock::now();
  auto last_change = start;
  std::size_t nodes = 0, topics = 0;
  while (std::chrono::steady_clock::now() - start < limit) {
    const std::size_t n = ctx.nodes().size(), t = ctx.topics().size();
    if (n != nodes || t != topics) {
      nodes = n;
      topics = t;
      last_change = std::chrono::steady_clock::now();
    }
    if (std::chrono::steady_clock::now() - last_change > std::chrono::milliseconds(500) &&
        std::chrono::steady_clock::now() - start > std::chrono::milliseconds(1200))
      break;
    std::this_thread::sleep_for(std::chrono::milliseconds(20));
  }
}

}  // namespace ironflight::cli
