// Strict YAML reading: error format, file loading failures, required / optional /
// unknown keys, wrong types and fixed-size numeric lists.
#include "core/io/yaml_reader.h"

#include <gtest/gtest.h>

#include <string>
#include <vector>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

using testing_support::ScratchDir;

bool Contains(const std::string& haystack, const std::string& needle) {
  return haystack.find(needle) != std::string::npos;
}

TEST(YamlErrorsTest, FormatsFilePathAndProblem) {
  YamlErrors e("conf/x.yaml");
  EXPECT_TRUE(e.empty());
  EXPECT_EQ(e.file(), "conf/x.yaml");
  e.Add("a.b[2]", "is bad");
  e.Add("", "file-level problem");
  EXPECT_FALSE(e.empty());
  EXPECT_EQ(e.ToString(), "conf/x.yaml: a.b[2]: is bad\nconf/x.yaml: file-level problem");
}

TEST(LoadYamlFileTest, ReportsMissingEmptyAndMalformedFilesWithThePath) {
  const ScratchDir dir("sonarfleet_yaml_reader_test_");
  const std::string missing = dir.Path("nope.yaml");
  const auto r1 = LoadYamlFile(missing);
  ASSERT_FALSE(r1.ok());
  EXPECT_EQ(r1.error().rfind(missing, 0), 0u) << r1.error();  // starts with the path
  EXPECT_TRUE(Contains(r1.error(), "cannot open")) << r1.error();

  const std::string empty = dir.Write("empty.yaml", "# only a comment\n");
  const auto r2 = LoadYamlFile(empty);
  ASSERT_FALSE(r2.ok());
  EXPECT_TRUE(Contains(r2.error(), empty)) << r2.error();
  EXPECT_TRUE(Contains(r2.error(), "empty")) << r2.error();

  const std::string bad = dir.Write("bad.yaml", "a: 1\nb: [1, 2\nc: 3\n");
  const auto r3 = LoadYamlFile(bad);
  ASSERT_FALSE(r3.ok());
  EXPECT_TRUE(Contains(r3.error(), bad)) << r3.error();
  EXPECT_TRUE(Contains(r3.error(), "syntax error at line")) << r3.error();

  const std::string good = dir.Write("good.yaml", "a: 1\nb: [1, 2]\n");
  const auto r4 = LoadYamlFile(good);
  ASSERT_TRUE(r4.ok()) << r4.error();
  EXPECT_EQ((*r4)["a"].as<int>(), 1);
  EXPECT_TRUE(r4.error().empty());
}

TEST(YamlMapTest, ReadsRequiredAndOptionalValues) {
  const YAML::Node n = YAML::Load("i: 3\nd: 2.5\ns: hello\nb: true\nnull_value: ~\n");
  YamlErrors errors("f.yaml");
  {
    YamlMap m(n, "", &errors);
    ASSERT_TRUE(m.valid());
    int i = 0;
    double d = 0;
    std::string s;
    bool b = false;
    EXPECT_TRUE(m.Required("i", &i));
    EXPECT_TRUE(m.Required("d", &d));
    EXPECT_TRUE(m.Optional("s", &s));
    EXPECT_TRUE(m.Optional("b", &b));
    EXPECT_EQ(i, 3);
    EXPECT_EQ(d, 2.5);
    EXPECT_EQ(s, "hello");
    EXPECT_TRUE(b);
    double kept = 7.0;
    EXPECT_FALSE(m.Optional("absent", &kept));
    EXPECT_EQ(kept, 7.0);
    // A null value counts as absent.
    EXPECT_FALSE(m.Optional("null_value", &kept));
    EXPECT_EQ(kept, 7.0);
    EXPECT_TRUE(m.Has("i"));
    EXPECT_FALSE(m.Has("null_value"));
    EXPECT_FALSE(m.Has("absent"));
  }
  EXPECT_TRUE(errors.empty()) << errors.ToString();
}

TEST(YamlMapTest, MissingRequiredKeyNamesThePath) {
  const YAML::Node n = YAML::Load("inner: {a: 1, b: ~}\n");
  YamlErrors errors("robots.yaml");
  {
    YamlMap root(n, "", &errors);
    YamlMap inner(root.Child("inner"), "robots[2].inner", &errors);
    int a = 0, b = 0, c = 0;
    EXPECT_TRUE(inner.Required("a", &a));
    EXPECT_FALSE(inner.Required("b", &b));
    EXPECT_FALSE(inner.Required("c", &c));
  }
  EXPECT_EQ(errors.ToString(),
            "robots.yaml: robots[2].inner.b: missing required key\n"
            "robots.yaml: robots[2].inner.c: missing required key");
}

TEST(YamlMapTest, WrongTypesAreReportedNotThrown) {
  const YAML::Node n = YAML::Load("d: abc\ni: 1.5\nlist: [1, 2]\nflag: maybe\n");
  YamlErrors errors("t.yaml");
  {
    YamlMap m(n, "top", &errors);
    double d = 1.0;
    int i = 4;
    double list = 0;
    bool flag = false;
    EXPECT_FALSE(m.Required("d", &d));
    EXPECT_FALSE(m.Required("i", &i));
    EXPECT_FALSE(m.Optional("list", &list));
    EXPECT_FALSE(m.Optional("flag", &flag));
    EXPECT_EQ(d, 1.0);  // untouched on failure
    EXPECT_EQ(i, 4);
  }
  const std::string s = errors.ToString();
  EXPECT_TRUE(Contains(s, "t.yaml: top.d: wrong type for value 'abc'")) << s;
  EXPECT_TRUE(Contains(s, "t.yaml: top.i: wrong type for value '1.5'")) << s;
  EXPECT_TRUE(Contains(s, "t.yaml: top.list: wrong type for value '<non-scalar>'")) << s;
  EXPECT_TRUE(Contains(s, "t.yaml: top.flag: wrong type")) << s;
}

TEST(YamlMapTest, UnknownKeysAreReportedWhenTheMapGoesOutOfScope) {
  const YAML::Node n = YAML::Load("known: 1\nchild: {x: 1}\ntypo_key: 2\nother: 3\n");
  YamlErrors errors("u.yaml");
  {
    YamlMap m(n, "", &errors);
    int k = 0;
    m.Required("known", &k);
    m.Child("child");  // Child() marks the key as known without reading it
    EXPECT_TRUE(errors.empty()) << "reported before the end of the scope";
  }
  EXPECT_EQ(errors.ToString(), "u.yaml: unknown key 'typo_key'\nu.yaml: unknown key 'other'");
}

TEST(YamlMapTest, LookingUpAbsentKeysDoesNotInventKeys) {
  // Reading absent keys through the map must not add them to the node (yaml-cpp's
  // non-const operator[] creates placeholders), or the unknown-key check would see them.
  YAML::Node n = YAML::Load("a: 1\n");
  YamlErrors errors("p.yaml");
  {
    YamlMap m(n, "", &errors);
    int a = 0, b = 0;
    m.Required("a", &a);
    m.Optional("b", &b);
    m.Child("c");
  }
  EXPECT_TRUE(errors.empty()) << errors.ToString();
  EXPECT_EQ(n.size(), 1u);
  EXPECT_EQ(YAML::Dump(n), "a: 1");
}

TEST(YamlMapTest, NonMappingNodeIsOneError) {
  for (const char* text : {"[1, 2, 3]", "just a scalar"}) {
    const YAML::Node n = YAML::Load(text);
    YamlErrors errors("n.yaml");
    {
      YamlMap m(n, "sonar", &errors);
      EXPECT_FALSE(m.valid());
      int x = 0;
      EXPECT_FALSE(m.Required("x", &x));
      EXPECT_FALSE(m.Has("x"));
      const YAML::Node child = m.Child("x");
      EXPECT_TRUE(!child.IsDefined() || child.IsNull());
    }
    EXPECT_EQ(errors.ToString(), "n.yaml: sonar: expected a mapping of key: value") << text;
  }
  // An absent child (e.g. a missing `limits:` block) is reported the same way.
  YamlErrors errors("n.yaml");
  {
    const YAML::Node root = YAML::Load("a: 1");
    YamlMap m(root, "", &errors);
    int a = 0;
    m.Required("a", &a);
    YamlMap limits(m.Child("limits"), "limits", &errors);
  }
  EXPECT_EQ(errors.ToString(), "n.yaml: limits: expected a mapping of key: value");
}

TEST(YamlMapTest, PathOf) {
  YamlErrors errors("x");
  const YAML::Node n = YAML::Load("{}");
  YamlMap root(n, "", &errors);
  YamlMap nested(n, "robots[1].sonar", &errors);
  EXPECT_EQ(root.PathOf("name"), "name");
  EXPECT_EQ(nested.PathOf("mounts"), "robots[1].sonar.mounts");
  EXPECT_EQ(nested.errors(), &errors);
}

TEST(ReadVectorTest, FixedSizeNumericLists) {
  YamlErrors errors("v.yaml");
  std::vector<double> v;
  EXPECT_TRUE(ReadVector(YAML::Load("[1, -2.5, 3e2]"), "pose", 3, &v, &errors));
  EXPECT_EQ(v, (std::vector<double>{1.0, -2.5, 300.0}));
  EXPECT_TRUE(errors.empty());
  EXPECT_FALSE(ReadVector(YAML::Load("[1, 2]"), "robots[0].pose", 3, &v, &errors));
  EXPECT_FALSE(ReadVector(YAML::Load("[1, x, 3]"), "robots[1].pose", 3, &v, &errors));
  EXPECT_FALSE(ReadVector(YAML::Load("7"), "robots[2].pose", 3, &v, &errors));
  EXPECT_FALSE(ReadVector(YAML::Node(), "robots[3].pose", 3, &v, &errors));
  EXPECT_EQ(errors.ToString(),
            "v.yaml: robots[0].pose: expected a list of 3 numbers\n"
            "v.yaml: robots[1].pose: expected numbers\n"
            "v.yaml: robots[2].pose: expected a list of 3 numbers\n"
            "v.yaml: robots[3].pose: expected a list of 3 numbers");
}

}  // namespace
}  // namespace sonarfleet::io
