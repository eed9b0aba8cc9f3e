#include "ironflight/qp/qp_io.hpp"
#include "ironflight/qp/qp_solver.hpp"
#include "qp_test_util.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <sstream>

using namespace ironflight::qp;
using namespace ironflight::qp::test;
using Eigen::VectorXd;

namespace {

std::string tempPath(const std::string& name) {
  return ::testing::TempDir() + "qp_io_" + std::to_string(::getpid()) + "_" + name;
}

std::string writeText(const std::string& name, const std::string& text) {
  const std::string path = tempPath(name);
  std::ofstream(path) << text;
  return path;
}

// A small valid file; tests corrupt single lines of it.
const char* kValid =
    "ironflight-qp 1\n"  // 1
    "# a comment\n"      // 2
    "dimensions 2 1\n"   // 3
    "P 2\n"              // 4
    "0 0 2\n"            // 5
    "1 1 2\n"            // 6
    "A 2\n"              // 7
    "0 0 1\n"            // 8
    "0 1 1\n"            // 9
    "q\n"                // 10
    "0\n"                // 11
    "0\n"                // 12
    "l\n"                // 13
    "1\n"                // 14
    "u\n"                // 15
    "inf\n"              // 16
    "end\n";             // 17

std::string replaceLine(const std::string& text, int line, const std::string& with) {
  std::istringstream in(text);
  std::ostringstream out;
  std::string l;
  for (int k = 1; std::getline(in, l); ++k) out << (k == line ? with : l) << "\n";
  return out.str();
}

void expectFileError(const std::string& text, int line, const std::string& word) {
  const std::string path = writeText("bad.qp", text);
  try {
    readQp(path);
    FAIL() << "accepted a malformed file, expected error at line " << line;
  } catch (const QpFileError& e) {
    EXPECT_EQ(e.line(), line) << e.what();
    EXPECT_NE(std::string(e.what()).find(word), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find(path + ":" + std::to_string(line) + ":"), std::string::npos) << e.what();
  }
  std::remove(path.c_str());
}

int runTool(const std::string& args, std::string* output = nullptr) {
  const char* bin = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string exe = std::string(bin ? bin : "build/bin") + "/qp_solve";
  const std::string out = tempPath("tool.out");
  const int rc = std::system((exe + " " + args + " > " + out + " 2>&1").c_str());
  if (output) {
    std::ifstream in(out);
    std::stringstream ss;
    ss << in.rdbuf();
    *output = ss.str();
  }
  std::remove(out.c_str());
  return WIFEXITED(rc) ? WEXITSTATUS(rc) : -1;
}

bool toolAvailable() {
  const char* bin = std::getenv("IRONFLIGHT_BIN_DIR");
  const std::string exe = std::string(bin ? bin : "build/bin") + "/qp_solve";
  return ::access(exe.c_str(), X_OK) == 0;
}

}  // namespace

TEST(QpFile, ReadsTheDocumentedExample) {
  const std::string path = writeText("valid.qp", kValid);
  const QpProblem p = readQp(path);
  std::remove(path.c_str());
  EXPECT_EQ(p.P.rows(), 2);
  EXPECT_EQ(p.A.rows(), 1);
  EXPECT_DOUBLE_EQ(p.P.coeff(1, 1), 2.0);
  EXPECT_DOUBLE_EQ(p.A.coeff(0, 1), 1.0);
  EXPECT_TRUE(std::isinf(p.u[0]) && p.u[0] > 0);
  const QpResult r = solveQp(p);
  ASSERT_EQ(r.status, QpStatus::Solved);
  EXPECT_NEAR(r.x[0], 0.5, 1e-6);
}

TEST(QpFile, WriteReadRoundTripIsExact) {
  QpProblem p = randomFeasibleProblem(30, 40, 17);  // has ±inf bounds and equalities
  const std::string path = tempPath("roundtrip.qp");
  writeQp(path, p);
  const QpProblem r = readQp(path);
  std::remove(path.c_str());
  const SparseMatrix Pu = p.P.triangularView<Eigen::Upper>();
  EXPECT_EQ(Eigen::MatrixXd(r.P), Eigen::MatrixXd(Pu));
  EXPECT_EQ(Eigen::MatrixXd(r.A), Eigen::MatrixXd(p.A));
  EXPECT_EQ(r.q, p.q);
  EXPECT_EQ(r.l, p.l);
  EXPECT_EQ(r.u, p.u);
  const QpResult a = solveQp(p), b = solveQp(r);
  ASSERT_EQ(a.status, QpStatus::Solved);
  ASSERT_EQ(b.status, QpStatus::Solved);
  EXPECT_NEAR(a.objective, b.objective, 1e-9 * (1 + std::abs(a.objective)));
}

TEST(QpFile, WriteRejectsInvalidProblem) {
  QpProblem p = randomFeasibleProblem(4, 3, 1);
  p.l = VectorXd::Zero(2);
  EXPECT_THROW(writeQp(tempPath("never.qp"), p), std::invalid_argument);
}

TEST(QpFile, MalformedFilesReportTheLine) {
  const std::string v = kValid;
  expectFileError(replaceLine(v, 1, "ironflight-qp 2"), 1, "version");
  expectFileError(replaceLine(v, 1, "osqp 1"), 1, "header");
  expectFileError(replaceLine(v, 3, "dimensions 2"), 3, "dimensions");
  expectFileError(replaceLine(v, 3, "dimensions x 1"), 3, "integer");
  expectFileError(replaceLine(v, 5, "0 5 2"), 5, "out of range");
  expectFileError(replaceLine(v, 6, "1 0 2"), 6, "upper triangle");
  expectFileError(replaceLine(v, 6, "0 0 3"), 6, "twice");
  expectFileError(replaceLine(v, 8, "0 0 abc"), 8, "not a number");
  expectFileError(replaceLine(v, 9, "0 1 nan"), 9, "NaN");
  expectFileError(replaceLine(v, 11, "inf"), 11, "infinite");
  expectFileError(replaceLine(v, 14, "1 2"), 14, "one number");
  expectFileError(replaceLine(v, 15, "upper"), 15, "'u'");
  expectFileError(replaceLine(v, 17, "finish"), 17, "'end'");
  expectFileError(v + "extra\n", 18, "after 'end'");
  expectFileError("ironflight-qp 1\ndimensions 2 1\nP 3\n0 0 1\n", 4, "end of file");
}

TEST(QpFile, MissingFileIsAnError) { EXPECT_THROW(readQp(tempPath("does_not_exist.qp")), QpFileError); }

TEST(QpSolveTool, ExitCodesAndOutput) {
  if (!toolAvailable()) GTEST_SKIP() << "qp_solve not built";
  const std::string good = writeText("tool_good.qp", kValid);
  std::string out;
  EXPECT_EQ(runTool(good, &out), 0) << out;
  EXPECT_NE(out.find("status: Solved"), std::string::npos) << out;
  EXPECT_NE(out.find("objective: 0.5"), std::string::npos) << out;
  for (const char* key : {"primal_residual: ", "dual_residual: ", "duality_gap: ", "iterations: ", "solve_time_s: "})
    EXPECT_NE(out.find(key), std::string::npos) << key << "\n" << out;
  EXPECT_EQ(runTool(good + " --max-iter 1", &out), 1) << out;
  EXPECT_NE(out.find("status: IterationLimit"), std::string::npos) << out;
  // Infeasible: x1 + x2 >= 1 and x1 + x2 <= 0.
  const std::string inf_text =
      "ironflight-qp 1\ndimensions 2 2\nP 0\nA 4\n0 0 1\n0 1 1\n1 0 1\n1 1 1\n"
      "q\n0\n0\nl\n1\n-inf\nu\ninf\n0\nend\n";
  const std::string inf_path = writeText("tool_inf.qp", inf_text);
  EXPECT_EQ(runTool(inf_path, &out), 1) << out;
  EXPECT_NE(out.find("status: PrimalInfeasible"), std::string::npos) << out;
  const std::string bad = writeText("tool_bad.qp", replaceLine(std::string(kValid), 8, "0 0 abc"));
  EXPECT_EQ(runTool(bad, &out), 2) << out;
  EXPECT_NE(out.find(":8:"), std::string::npos) << out;
  EXPECT_EQ(runTool(good + " --eps", &out), 2);
  EXPECT_EQ(runTool("", &out), 2);
  EXPECT_EQ(runTool("--help", &out), 0);
  EXPECT_NE(out.find("usage"), std::string::npos);
  for (const auto& p : {good, inf_path, bad}) std::remove(p.c_str());
}
