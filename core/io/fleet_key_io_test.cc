#include "core/io/fleet_key_io.h"

#include <gtest/gtest.h>
#include <sys/stat.h>

#include "core/common/testing/scratch_dir.h"

namespace sonarfleet::io {
namespace {

const char* kSecret = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";

std::string WriteKeyFile(const testing_support::ScratchDir& dir, const std::string& name, const std::string& text,
                         mode_t mode = 0600) {
  const std::string p = dir.Write(name, text);
  ::chmod(p.c_str(), mode);
  return p;
}

TEST(FleetKeyIo, RoundTripsAndKeepsTheFilePrivate) {
  testing_support::ScratchDir dir("keys");
  security::Keyring ring;
  ASSERT_TRUE(ring.Add({1, security::KeyRole::kServer, security::RandomSecret()}));
  ASSERT_TRUE(ring.Add({7, security::KeyRole::kOperator, security::RandomSecret()}));
  const std::string path = dir.Path("fleet.keys.yaml");
  ASSERT_TRUE(SaveKeyring(ring, path));
  struct stat st {};
  ASSERT_EQ(::stat(path.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  auto back = LoadKeyring(path);
  ASSERT_TRUE(back) << back.error();
  ASSERT_EQ(back->size(), 2u);
  EXPECT_EQ(back->Find(7)->role, security::KeyRole::kOperator);
  EXPECT_EQ(back->Find(1)->secret, ring.Find(1)->secret);
}

TEST(FleetKeyIo, BadFilesNameTheFileAndTheKey) {
  testing_support::ScratchDir dir("keys");
  const std::string head = "format_version: 1\nkeys:\n";
  auto err = [&](const std::string& name, const std::string& text, mode_t mode = 0600) {
    auto r = LoadKeyring(WriteKeyFile(dir, name, text, mode));
    EXPECT_FALSE(r) << name;
    return r ? std::string() : r.error();
  };
  EXPECT_NE(err("a", head + "  - {id: 1, role: server, secret_hex: \"" + kSecret + "\"}\n", 0644).find("chmod 600"),
            std::string::npos);
  EXPECT_NE(err("b", head + "  - {id: 1, role: king, secret_hex: \"" + kSecret + "\"}\n").find("keys[0].role"),
            std::string::npos);
  EXPECT_NE(err("c", head + "  - {id: 1, role: server, secret_hex: \"abcd\"}\n").find("keys[0].secret_hex"),
            std::string::npos);
  EXPECT_NE(err("d", head + "  - {id: 1, role: server, secret_hex: \"" + kSecret + "\", colour: red}\n").find("colour"),
            std::string::npos);
  EXPECT_NE(err("e", head + "  - {id: 1, role: server, secret_hex: \"" + kSecret + "\"}\n  - {id: 1, role: rig, secret_hex: \"" +
                         kSecret + "\"}\n").find("duplicate"),
            std::string::npos);
  EXPECT_NE(err("f", "format_version: 1\nkeys: []\n").find("keys"), std::string::npos);
  EXPECT_NE(err("g", "format_version: [\n").find("/g"), std::string::npos);
  EXPECT_FALSE(LoadKeyring(dir.Path("missing")));
}

}  // namespace
}  // namespace sonarfleet::io
