#include "ironflight/report/gnuplot.hpp"

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <fstream>
#include <sstream>

namespace ironflight::report {

namespace fs = std::filesystem;

std::string base64(const std::vector<std::uint8_t>& b) {
  static const char* abc = "ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
  std::string out;
  out.reserve((b.size() + 2) / 3 * 4);
  std::size_t i = 0;
  for (; i + 2 < b.size(); i += 3) {
    const std::uint32_t v = (b[i] << 16) | (b[i + 1] << 8) | b[i + 2];
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += abc[(v >> 6) & 63];
    out += abc[v & 63];
  }
  if (i + 1 == b.size()) {
    const std::uint32_t v = b[i] << 16;
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += "==";
  } else if (i + 2 == b.size()) {
    const std::uint32_t v = (b[i] << 16) | (b[i + 1] << 8);
    out += abc[(v >> 18) & 63];
    out += abc[(v >> 12) & 63];
    out += abc[(v >> 6) & 63];
    out += '=';
  }
  return out;
}

std::string gnuplotQuoted(const std::string& s) {
  std::string out = "\"";
  for (char c : s) {
    if (c == '"' || c == '\\') out += '\\';
    out += c;
  }
  return out + "\"";
}

int runProcess(const std::vector<std::string>& argv, const fs::path& log) {
  const pid_t pid = fork();
  if (pid < 0) throw ReportError("cannot fork to run " + argv[0]);
  if (pid == 0) {
    FILE* out = std::fopen(log.c_str(), "w");
    if (out) {
      dup2(fileno(out), STDOUT_FILENO);
      dup2(fileno(out), STDERR_FILENO);
    }
    std::vector<char*> args;
    for (const auto& a : argv) args.push_back(const_cast<char*>(a.c_str()));
    args.push_back(nullptr);
    execvp(args[0], args.data());
    _exit(127);
  }
  int status = 0;
  waitpid(pid, &status, 0);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

std::string readFileBytes(const fs::path& p) {
  std::ifstream f(p, std::ios::binary);
  std::stringstream s;
  s << f.rdbuf();
  return s.str();
}

std::string pngDataUri(const fs::path& png) {
  const std::string bytes = readFileBytes(png);
  if (bytes.empty()) throw ReportError("gnuplot wrote no " + png.string());
  return "data:image/png;base64," + base64(std::vector<std::uint8_t>(bytes.begin(), bytes.end()));
}

std::string Plotter::pickTerminal() {
  for (const char* term : {"pngcairo", "png"}) {
    const int rc = runProcess({gnuplot, "-e", std::string("set terminal ") + term}, dir / "gnuplot_probe.log");
    if (rc == 127) throw ReportError("cannot run '" + gnuplot + "' (install gnuplot-nox)");
    if (rc == 0) {
      fs::remove(dir / "gnuplot_probe.log");
      return term;
    }
  }
  throw ReportError("gnuplot has neither the pngcairo nor the png terminal");
}

fs::path Plotter::draw(const std::string& name, const std::string& body) {
  if (terminal.empty()) terminal = pickTerminal();
  const fs::path script = dir / (name + ".gp");
  const fs::path png = dir / (name + ".png");
  std::ofstream f(script);
  f << "set terminal " << terminal << " size " << width << "," << height
    << (terminal == "pngcairo" ? " font \"sans,10\"" : "") << "\n";
  f << "set output " << gnuplotQuoted(png.string()) << "\n";
  // noenhanced: topic and figure names have underscores, not subscripts.
  f << "set termoption noenhanced\nset grid\nset key outside right top\n";
  f << body;
  f << "unset output\n";
  f.close();
  const fs::path log = dir / (name + ".log");
  const int rc = runProcess({gnuplot, script.string()}, log);
  if (rc != 0) throw ReportError("gnuplot failed on " + script.string() + ": " + readFileBytes(log));
  fs::remove(log);
  return png;
}

std::string gnuplotNoData(const std::string& what) {
  return "set label 1 " + gnuplotQuoted(what) + " at graph 0.5,0.5 center font \",14\"\n" +
         "unset key\nplot [0:1][0:1] NaN notitle\nunset label 1\nset key outside right top\n";
}

std::string writeReportHtml(const fs::path& dir, const std::string& page) {
  const std::string file = (dir / "report.html").string();
  std::ofstream f(file);
  f << page << "</body></html>\n";
  if (!f) throw ReportError("cannot write " + file);
  return file;
}

}  // namespace ironflight::report
