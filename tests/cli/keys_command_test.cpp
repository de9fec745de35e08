// Tests of `dcservo keys SECTION` (src/cli/keys_command.cpp): one section and
// its subsections, in both formats; an unknown section exits 2 with the list
// and a suggestion; no SECTION is the whole reference, unchanged.
#include <gtest/gtest.h>

#include <string>

#include "dcservo/scenario/scenario_schema.hpp"

#include "test_files.hpp"

namespace {

TEST(KeysCommand, OneSectionAndItsSubsections) {
  const auto dir = dcservo::test::fresh_test_folder("keys_command_test");
  const auto r = dcservo::test::run_cli("keys controller", dir);
  ASSERT_EQ(r.status, 0) << r.err;
  EXPECT_NE(r.out.find("## [[controller]]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("## [controller.estimator]"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("| `kp` |"), std::string::npos);
  EXPECT_EQ(r.out.find("## [plant]"), std::string::npos) << r.out;
  EXPECT_EQ(r.out.find("| `duration_s` |"), std::string::npos);

  const auto plain = dcservo::test::run_cli("keys controller.estimator --no-markdown", dir);
  ASSERT_EQ(plain.status, 0) << plain.err;
  EXPECT_NE(plain.out.find("controller.estimator.forgetting"), std::string::npos) << plain.out;
  EXPECT_EQ(plain.out.find("controller.kp"), std::string::npos) << plain.out;

  const auto top = dcservo::test::run_cli("keys top", dir);
  ASSERT_EQ(top.status, 0) << top.err;
  EXPECT_NE(top.out.find("| `duration_s` |"), std::string::npos) << top.out;
  EXPECT_EQ(top.out.find("| `kp` |"), std::string::npos);

  EXPECT_EQ(dcservo::test::run_cli("keys", dir).out, dcservo::io::schema_markdown());
}

TEST(KeysCommand, AnUnknownSectionExitsTwoWithTheList) {
  const auto dir = dcservo::test::fresh_test_folder("keys_command_test");
  const auto r = dcservo::test::run_cli("keys controler", dir);
  EXPECT_EQ(r.status, 2);
  EXPECT_TRUE(r.out.empty()) << r.out;
  EXPECT_NE(r.err.find("unknown section 'controler' (did you mean 'controller'?)"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("plant"), std::string::npos) << r.err;
  EXPECT_NE(r.err.find("top"), std::string::npos) << r.err;
}

}  // namespace
