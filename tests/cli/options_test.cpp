// The option parsing the CLI commands share (cli/options.hpp): both value forms, a missing
// value, flags, the one positional CONFIG, --jobs, and the one-line bad-usage exit.
#include "cli/options.hpp"

#include <gtest/gtest.h>

#include <sstream>
#include <string>
#include <vector>

using namespace hardshock;

TEST(Options, AValueIsTheNextArgumentOrAfterTheEqualsSign) {
  const std::vector<std::string> args = {"--out", "a", "--out=b", "--outer", "--check", "x.toml"};
  std::vector<std::string> outs;
  bool check = false;
  std::string positional, unknown;
  for (ArgWalk a(args); a.next();) {
    if (a.option("--out"))
      outs.push_back(a.value());
    else if (a.flag("--check"))
      check = true;
    else if (a.is_option())
      unknown = a.arg();
    else
      positional = a.arg();
  }
  EXPECT_EQ(outs, (std::vector<std::string>{"a", "b"}));
  EXPECT_TRUE(check);
  EXPECT_EQ(unknown, "--outer");  // a longer name is not the option
  EXPECT_EQ(positional, "x.toml");
}

TEST(Options, AMissingValueAndAnUnknownOptionAreUsageErrors) {
  const std::vector<std::string> args = {"--bogus", "--out"};
  ArgWalk a(args);
  ASSERT_TRUE(a.next());
  EXPECT_FALSE(a.option("--out"));
  EXPECT_STREQ(a.unknown("run").what(), "option --bogus is unknown (see hardshock run --help)");
  ASSERT_TRUE(a.next());
  try {
    a.option("--out");
    FAIL() << "no value";
  } catch (const UsageError& e) {
    EXPECT_STREQ(e.what(), "option --out needs a value");
  }
  EXPECT_FALSE(a.next());
}

TEST(Options, ConfigArgsTakeSetsAndOneConfig) {
  const std::vector<std::string> args = {"--set", "system.n=10", "c.toml", "--set=run.seed=3",
                                         "d.toml"};
  ConfigArgs c;
  ArgWalk a(args);
  for (int k = 0; k < 3; ++k) {  // --set VALUE, c.toml, --set=VALUE
    ASSERT_TRUE(a.next());
    EXPECT_TRUE(c.take(a));
  }
  EXPECT_EQ(c.path, "c.toml");
  EXPECT_EQ(c.sets, (std::vector<std::string>{"system.n=10", "run.seed=3"}));
  ASSERT_TRUE(a.next());
  EXPECT_THROW(c.take(a), UsageError);  // a second CONFIG
  ConfigArgs defaults;
  defaults.sets = {"system.n=10"};
  EXPECT_EQ(defaults.load().integer("system.n"), 10);
}

TEST(Options, JobsAreAnIntegerFrom1To1024) {
  EXPECT_EQ(parse_jobs("1"), 1u);
  EXPECT_EQ(parse_jobs("1024"), 1024u);
  for (const char* bad : {"0", "1025", "2x", "", "-1", "1.5"})
    EXPECT_THROW(parse_jobs(bad), UsageError) << bad;
}

TEST(Options, BadUsageIsOneLineAndExitCode2) {
  std::ostringstream err;
  EXPECT_EQ(exit_on_bad_usage(err, [] { return 7; }), 7);
  EXPECT_EQ(err.str(), "");
  EXPECT_EQ(exit_on_bad_usage(err, []() -> int { throw UsageError("option --x is unknown"); }), 2);
  EXPECT_EQ(err.str(), "hardshock: option --x is unknown\n");
  std::ostringstream err2;
  EXPECT_EQ(exit_on_bad_usage(err2, []() -> int { throw ConfigError("config key 'a' bad"); }), 2);
  EXPECT_EQ(err2.str(), "hardshock: config key 'a' bad\n");
}
