#include "common/run_dir.h"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace wingman {
namespace {

namespace fs = std::filesystem;

std::string ReadAll(const fs::path& p) {
  std::ifstream in(p);
  std::stringstream ss;
  ss << in.rdbuf();
  return ss.str();
}

TEST(RunDir, CreatesLayout) {
  const fs::path root = fs::temp_directory_path() / "wingman_rundir_test";
  fs::remove_all(root);
  RunDir run(root);
  EXPECT_TRUE(fs::is_directory(run.logs_dir()));
  EXPECT_TRUE(fs::is_directory(run.checkpoints_dir()));
  EXPECT_EQ(run.config_file(), root / "config.yaml");
}

TEST(RunDir, AtomicWriteReplacesWholeFileAndLeavesNoTemporary) {
  const fs::path dir = fs::temp_directory_path() / "wingman_atomic_test";
  fs::remove_all(dir);
  fs::create_directories(dir);
  const fs::path file = dir / "x.bin";
  WriteFileAtomic(file, "first version");
  WriteFileAtomic(file, "second");
  EXPECT_EQ(ReadAll(file), "second");
  int entries = 0;
  for ([[maybe_unused]] const auto& e : fs::directory_iterator(dir)) ++entries;
  EXPECT_EQ(entries, 1);
}

TEST(RunDir, JsonlWriterAppendsOneObjectPerLine) {
  const fs::path file = fs::temp_directory_path() / "wingman_jsonl_test.jsonl";
  fs::remove(file);
  {
    JsonlWriter w(file);
    w.Write({{"step", 1}, {"loss", 0.5}});
    w.Write({{"step", 2}, {"loss", 0.25}});
  }
  std::ifstream in(file);
  std::string line;
  int n = 0;
  while (std::getline(in, line)) {
    const auto j = nlohmann::json::parse(line);
    EXPECT_EQ(j["step"].get<int>(), ++n);
  }
  EXPECT_EQ(n, 2);
}

}  // namespace
}  // namespace wingman
