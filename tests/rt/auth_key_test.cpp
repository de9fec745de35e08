// Key files (src/rt/auth_key.hpp, docs/hardware.md "Keys"): 64 hex digits
// on one line, written by keygen with mode 0600 and never overwritten; a file
// that group or others may access is refused, as ssh refuses a private key;
// anything but a key is refused; session ids are random and never 0.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <set>

#include "dcservo/os/config_error.hpp"
#include "rt/auth_key.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo::rt;
using dcservo::io::ConfigError;

void write_file(const fs::path& p, const std::string& text, mode_t mode) {
  std::ofstream(p) << text;
  ::chmod(p.c_str(), mode);
}

const std::string kHex = "000102030405060708090a0b0c0d0e0f101112131415161718191a1b1c1d1e1f";

TEST(AuthKey, KeygenWritesAPrivateKeyThatReadsBack) {
  const fs::path dir = dcservo::test::fresh_test_folder("auth_key_test");
  const fs::path p = dir / "link.key";
  write_new_key_file(p.string());
  struct stat st{};
  ASSERT_EQ(::stat(p.c_str(), &st), 0);
  EXPECT_EQ(st.st_mode & 0777, 0600u);
  const std::string text = dcservo::test::read(p);
  ASSERT_EQ(text.size(), 65u);
  EXPECT_EQ(text.back(), '\n');
  const AuthKey key = read_key_file(p.string(), "--key");
  EXPECT_EQ(key_hex(key) + "\n", text);
  // Never overwritten.
  EXPECT_THROW(write_new_key_file(p.string()), ConfigError);
  EXPECT_EQ(dcservo::test::read(p), text);
  // Two keys differ (256 random bits).
  write_new_key_file((dir / "second.key").string());
  EXPECT_NE(dcservo::test::read(dir / "second.key"), text);
}

TEST(AuthKey, TheFormatIsSixtyFourHexDigitsOnOneLine) {
  const fs::path dir = dcservo::test::fresh_test_folder("auth_key_test");
  const fs::path p = dir / "k";
  for (const std::string& good : {kHex, kHex + "\n", std::string("000102030405060708090A0B0C0D0E0F101112131415161718191A1B1C1D1E1F")}) {
    fs::remove(p);
    write_file(p, good, 0600);
    EXPECT_EQ(key_hex(read_key_file(p.string(), "--key")), kHex) << good;
  }
  for (const std::string& bad : {kHex.substr(0, 62), kHex + "00", kHex + "\n\n", " " + kHex, kHex.substr(0, 63) + "g",
                                 std::string(""), kHex + "\r\n"}) {
    fs::remove(p);
    write_file(p, bad, 0600);
    EXPECT_THROW((void)read_key_file(p.string(), "--key"), ConfigError) << bad;
  }
}

TEST(AuthKey, AKeyThatGroupOrOthersMayAccessIsRefused) {
  const fs::path dir = dcservo::test::fresh_test_folder("auth_key_test");
  const fs::path p = dir / "k";
  write_file(p, kHex + "\n", 0600);
  EXPECT_NO_THROW((void)read_key_file(p.string(), "--key"));
  ::chmod(p.c_str(), 0400);
  EXPECT_NO_THROW((void)read_key_file(p.string(), "--key"));
  for (mode_t mode : {0640, 0604, 0644, 0620, 0602, 0610}) {
    ::chmod(p.c_str(), mode);
    try {
      (void)read_key_file(p.string(), "--key");
      ADD_FAILURE() << std::oct << mode << " accepted";
    } catch (const ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("too open"), std::string::npos) << e.what();
    }
  }
}

TEST(AuthKey, OnlyARegularFileIsAKey) {
  const fs::path dir = dcservo::test::fresh_test_folder("auth_key_test");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  EXPECT_THROW((void)read_key_file((dir / "fifo").string(), "--key"), ConfigError);  // and does not block
  fs::create_directory(dir / "d");
  ::chmod((dir / "d").c_str(), 0700);
  EXPECT_THROW((void)read_key_file((dir / "d").string(), "--key"), ConfigError);
  EXPECT_THROW((void)read_key_file((dir / "missing").string(), "--key"), ConfigError);
}

TEST(AuthKey, SessionIdsAreRandomAndNeverZero) {
  std::set<std::uint64_t> ids;
  for (int n = 0; n < 1000; ++n) {
    const std::uint64_t id = random_session_id();
    EXPECT_NE(id, 0u);
    ids.insert(id);
  }
  EXPECT_EQ(ids.size(), 1000u);
}

}  // namespace
