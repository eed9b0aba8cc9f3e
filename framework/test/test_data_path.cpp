#include "ironflight/framework/data_path.hpp"

#include <gtest/gtest.h>

#include <cstdlib>
#include <filesystem>
#include <fstream>

using ironflight::framework::resolveDataPath;
namespace fs = std::filesystem;

TEST(DataPath, WorkingDirectoryFirstThenTheSourceDirectory) {
  const fs::path root = fs::path(::testing::TempDir()) / "ironflight_data_path";
  fs::create_directories(root / "src" / "models");
  fs::create_directories(root / "cwd" / "models");
  std::ofstream(root / "src" / "models" / "only_in_src.yaml") << "a: 1\n";
  std::ofstream(root / "src" / "models" / "both.yaml") << "a: 1\n";
  std::ofstream(root / "cwd" / "models" / "both.yaml") << "a: 2\n";
  const fs::path old_cwd = fs::current_path();
  fs::current_path(root / "cwd");
  ASSERT_EQ(setenv("IRONFLIGHT_SOURCE_DIR", (root / "src").c_str(), 1), 0);
  EXPECT_EQ(resolveDataPath("models/both.yaml"), "models/both.yaml");  // the working directory wins
  EXPECT_EQ(resolveDataPath("models/only_in_src.yaml"), (root / "src").string() + "/models/only_in_src.yaml");
  EXPECT_EQ(resolveDataPath("models/nowhere.yaml"), "models/nowhere.yaml");  // the loader says it is missing
  EXPECT_EQ(resolveDataPath("/abs/nowhere.yaml"), "/abs/nowhere.yaml");
  EXPECT_EQ(resolveDataPath(""), "");
  ASSERT_EQ(unsetenv("IRONFLIGHT_SOURCE_DIR"), 0);
  EXPECT_EQ(resolveDataPath("models/only_in_src.yaml"), "models/only_in_src.yaml");
  fs::current_path(old_cwd);
}
