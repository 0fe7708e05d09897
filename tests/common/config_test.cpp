#include "common/config.h"

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>

namespace wingman {
namespace {

struct Inner {
  double speed = 1.0;
  int steps = 200;
  std::string mode = "dynamic";
  std::vector<int> hidden = {84, 32};
  template <class V>
  void Visit(V& v) {
    v.Field("speed", speed, "speed in cells per step", 0.05, 5.0);
    v.Field("steps", steps, "step limit", 1, 100000);
    v.Choice("mode", mode, "collision mode", {"path", "dynamic"});
    v.Field("hidden", hidden, "hidden layer sizes", 1, 4096);
  }
};

struct Outer {
  uint64_t seed = 7;
  bool verbose = false;
  Inner env;
  template <class V>
  void Visit(V& v) {
    v.Field("seed", seed, "master seed");
    v.Field("verbose", verbose, "verbose output");
    v.Section("env", env);
  }
};

std::string ErrorOf(const std::function<void()>& fn) {
  try {
    fn();
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

std::filesystem::path WriteTemp(const std::string& name, const std::string& text) {
  const auto path = std::filesystem::temp_directory_path() / name;
  std::ofstream(path) << text;
  return path;
}

TEST(Config, DefaultsWhenNothingGiven) {
  const Outer c = ResolveConfig<Outer>("", {});
  EXPECT_EQ(c.seed, 7u);
  EXPECT_DOUBLE_EQ(c.env.speed, 1.0);
  EXPECT_EQ(c.env.hidden, (std::vector<int>{84, 32}));
}

TEST(Config, SetOverridesFileWhichOverridesDefaults) {
  const auto file = WriteTemp("wingman_cfg_a.yaml", "seed: 3\nenv:\n  speed: 2.5\n  steps: 50\n");
  const Outer c = ResolveConfig<Outer>(file.string(), {"env.steps=80", "env.hidden=[16, 8, 4]"});
  EXPECT_EQ(c.seed, 3u);
  EXPECT_DOUBLE_EQ(c.env.speed, 2.5);
  EXPECT_EQ(c.env.steps, 80);
  EXPECT_EQ(c.env.hidden, (std::vector<int>{16, 8, 4}));
  EXPECT_EQ(c.env.mode, "dynamic");
}

TEST(Config, UnknownKeyNamesKeyAndKnownKeys) {
  const std::string msg = ErrorOf([] { ResolveConfig<Outer>("", {"env.sped=2"}); });
  EXPECT_NE(msg.find("unknown key 'env.sped'"), std::string::npos) << msg;
  EXPECT_NE(msg.find("speed"), std::string::npos) << msg;
  const auto file = WriteTemp("wingman_cfg_b.yaml", "seed: 1\nbogus: 3\n");
  const std::string from_file = ErrorOf([&] { ResolveConfig<Outer>(file.string(), {}); });
  EXPECT_NE(from_file.find("unknown key 'bogus'"), std::string::npos) << from_file;
  EXPECT_NE(from_file.find("line 2"), std::string::npos) << from_file;
  EXPECT_NE(from_file.find(file.string()), std::string::npos) << from_file;
}

TEST(Config, OutOfRangeNamesKeyValueAndRange) {
  const std::string msg = ErrorOf([] { ResolveConfig<Outer>("", {"env.speed=-1"}); });
  EXPECT_NE(msg.find("env.speed"), std::string::npos) << msg;
  EXPECT_NE(msg.find("-1"), std::string::npos) << msg;
  EXPECT_NE(msg.find("[0.05, 5]"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf([] { ResolveConfig<Outer>("", {"env.hidden=[8, 0]"}); }).find("env.hidden"),
            std::string::npos);
  EXPECT_FALSE(ErrorOf([] { ResolveConfig<Outer>("", {"env.speed=nan"}); }).empty());
}

TEST(Config, WrongTypeAndBadChoiceRejected) {
  EXPECT_NE(ErrorOf([] { ResolveConfig<Outer>("", {"env.steps=many"}); }).find("is not of type integer"),
            std::string::npos);
  EXPECT_NE(ErrorOf([] { ResolveConfig<Outer>("", {"seed=-4"}); }).find("seed"), std::string::npos);
  const std::string msg = ErrorOf([] { ResolveConfig<Outer>("", {"env.mode=static"}); });
  EXPECT_NE(msg.find("{path, dynamic}"), std::string::npos) << msg;
  EXPECT_NE(ErrorOf([] { ResolveConfig<Outer>("", {"env=3"}); }), "");
  EXPECT_NE(ErrorOf([] { ResolveConfig<Outer>("", {"novalue"}); }).find("key=value"),
            std::string::npos);
}

TEST(Config, MalformedYamlNamesFileLineColumn) {
  const auto file = WriteTemp("wingman_cfg_c.yaml", "seed: 1\nenv: [\n");
  const std::string msg = ErrorOf([&] { ResolveConfig<Outer>(file.string(), {}); });
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  EXPECT_NE(msg.find("line"), std::string::npos) << msg;
}

TEST(Config, PrintedConfigRoundTripsExactly) {
  Outer c = ResolveConfig<Outer>("", {"env.speed=0.1", "verbose=true", "env.mode=path"});
  const auto file = WriteTemp("wingman_cfg_d.yaml", PrintConfig(c));
  const Outer back = ResolveConfig<Outer>(file.string(), {});
  EXPECT_EQ(back.env.speed, c.env.speed);  // bit-exact: printed with max_digits10
  EXPECT_EQ(back.verbose, true);
  EXPECT_EQ(back.env.mode, "path");
  EXPECT_NE(PrintConfig(c).find("speed in cells per step [0.05, 5]"), std::string::npos);
}

}  // namespace
}  // namespace wingman

namespace wingman {
namespace {

// Found by the config fuzzer: a key that is not a scalar (here a tagged flow key) must be a
// ConfigError naming the file, not a yaml-cpp exception.
TEST(Config, NonScalarKeyIsAConfigError) {
  const auto file = WriteTemp("wingman_cfg_e.yaml", "{seed: 1,!run: [1, 2, 3]}\n");
  const std::string msg = ErrorOf([&] { ResolveConfig<Outer>(file.string(), {}); });
  EXPECT_NE(msg.find(file.string()), std::string::npos) << msg;
  const auto map_key = WriteTemp("wingman_cfg_f.yaml", "? [a, b]\n: 3\n");
  EXPECT_NE(ErrorOf([&] { ResolveConfig<Outer>(map_key.string(), {}); }).find("not a plain name"),
            std::string::npos);
}

}  // namespace
}  // namespace wingman
