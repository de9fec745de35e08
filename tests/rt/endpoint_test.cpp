// Endpoints (src/rt/endpoint.hpp): which UDP hosts are loopback, and a serial
// endpoint opens only a character device (a pty here): a regular file, a
// directory, a FIFO or a symlink to a regular file is refused before it is
// opened for writing, and the file is left as it was.
#include <gtest/gtest.h>

#include <fcntl.h>
#include <stdlib.h>
#include <sys/stat.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>

#include "dcservo/os/config_error.hpp"
#include "rt/endpoint.hpp"
#include "test_files.hpp"

namespace {

namespace fs = std::filesystem;
using namespace dcservo::rt;

TEST(Endpoint, LoopbackIsOneTwoSevenSlashEight) {
  EXPECT_TRUE(is_loopback(parse_endpoint("udp://127.0.0.1:5", "--hardware")));
  EXPECT_TRUE(is_loopback(parse_endpoint("udp://localhost:5", "--hardware")));
  EXPECT_TRUE(is_loopback(parse_endpoint("udp://127.200.3.4:5", "--hardware")));
  EXPECT_FALSE(is_loopback(parse_endpoint("udp://128.0.0.1:5", "--hardware")));
  EXPECT_FALSE(is_loopback(parse_endpoint("udp://0.0.0.0:5", "--hardware")));
  EXPECT_FALSE(is_loopback(parse_endpoint("udp://192.168.1.20:5", "--hardware")));
}

TEST(Endpoint, SerialOpensAPtyAndRefusesEverythingElse) {
  const fs::path dir = dcservo::test::fresh_test_folder("endpoint_test");
  const int master = ::posix_openpt(O_RDWR | O_NOCTTY);
  ASSERT_GE(master, 0);
  ASSERT_EQ(::grantpt(master), 0);
  ASSERT_EQ(::unlockpt(master), 0);
  const std::string pty = ::ptsname(master);
  const int fd = open_serial_device(parse_endpoint("serial://" + pty, "--hardware"));
  EXPECT_GE(fd, 0);
  ::close(fd);
  fs::create_symlink(pty, dir / "tty-link");  // a symlink to a device is a device (/dev/serial/by-id/...)
  const int fd2 = open_serial_device(parse_endpoint("serial://" + (dir / "tty-link").string(), "--hardware"));
  EXPECT_GE(fd2, 0);
  ::close(fd2);
  ::close(master);

  const fs::path file = dir / "scratch.txt";
  std::ofstream(file) << "keep me\n";
  ::chmod(file.c_str(), 0644);
  const auto before = fs::last_write_time(file);
  fs::create_symlink(file, dir / "file-link");
  fs::create_directory(dir / "folder");
  ASSERT_EQ(::mkfifo((dir / "fifo").c_str(), 0600), 0);
  for (const fs::path& p : {file, dir / "file-link", dir / "folder", dir / "fifo"}) {
    try {
      (void)open_serial_device(parse_endpoint("serial://" + p.string(), "--hardware"));
      ADD_FAILURE() << p << " opened";
    } catch (const dcservo::io::ConfigError& e) {
      EXPECT_NE(std::string(e.what()).find("not a serial device"), std::string::npos) << e.what();
    }
  }
  EXPECT_EQ(dcservo::test::read(file), "keep me\n");
  EXPECT_EQ(fs::last_write_time(file), before);
  EXPECT_THROW((void)open_serial_device(parse_endpoint("serial://" + (dir / "missing").string(), "--hardware")),
               dcservo::io::ConfigError);
}

}  // namespace
