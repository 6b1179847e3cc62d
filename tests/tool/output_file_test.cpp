// SPDX-License-Identifier: MIT
// Safe output files (io/output_file.hpp), the OS reason of an unreadable input (io/text_file.hpp),
// control characters in messages (util/error.hpp) and write errors of CsvWriter.
#include <gtest/gtest.h>

#include <sys/stat.h>
#include <sys/sysmacros.h>
#include <sys/types.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include <canyon/io/csv.hpp>
#include <canyon/io/output_file.hpp>
#include <canyon/io/text_file.hpp>
#include <canyon/util/error.hpp>

namespace fs = std::filesystem;
using namespace canyon;

/// A fresh directory per test, removed afterwards.
class OutputFileTest : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("canyon_output_file_" + std::to_string(::getpid()) + "_" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string at(const std::string& name) const { return (dir_ / name).string(); }
  static std::string slurp(const std::string& p) {
    std::ifstream f(p, std::ios::binary);
    std::stringstream s;
    s << f.rdbuf();
    return s.str();
  }
  static void put(const std::string& p, const std::string& text) { std::ofstream(p, std::ios::binary) << text; }
  /// The message of the canyon::Error `f()` throws ("" if none).
  template <typename F>
  static std::string error_of(F&& f) {
    try {
      f();
    } catch (const Error& e) {
      return e.what();
    }
    return "";
  }
  fs::path dir_;
};

TEST(Printable, ControlCharactersAreEscapedOtherBytesKept) {
  const std::string in = std::string("a\0b", 3) + "\n\x1b[31m\x7f" + "\xc3\xa9";
  EXPECT_EQ(printable(in), "a\\x00b\\x0a\\x1b[31m\\x7f\xc3\xa9");
}

TEST(Printable, ParseErrorQuotingANulKeepsTheRestOfTheMessage) {
  const ParseError e("log.txt", 7, "Cn0DbHz", "not a number: '" + std::string("4\0" "5", 3) + "'");
  EXPECT_STREQ(e.what(), "log.txt:7: field 'Cn0DbHz': not a number: '4\\x005'");
}

TEST_F(OutputFileTest, UnreadableInputGivesTheOperatingSystemsReason) {
  EXPECT_NE(error_of([&] { io::read_text_file(at("missing.txt")); }).find("No such file or directory"), std::string::npos);
  EXPECT_NE(error_of([&] { io::read_text_file(dir_.string()); }).find("Is a directory"), std::string::npos);
}

TEST_F(OutputFileTest, FileOfMode000GivesPermissionDenied) {
  if (::geteuid() == 0) GTEST_SKIP() << "root reads a file of mode 000 (tests/tool/safety_test.sh checks it as nobody)";
  put(at("locked.txt"), "x");
  ::chmod(at("locked.txt").c_str(), 0);
  EXPECT_NE(error_of([&] { io::read_text_file(at("locked.txt")); }).find("Permission denied"), std::string::npos);
}

TEST_F(OutputFileTest, BadOutputPathsAreRefusedBeforeWriting) {
  EXPECT_NE(error_of([] { io::check_output("", "--out"); }).find("--out: empty file name"), std::string::npos);
  EXPECT_NE(error_of([&] { io::check_output(dir_.string(), "--out"); }).find("is a directory"), std::string::npos);
  EXPECT_NE(error_of([&] { io::check_output(at("no/such/dir/t.csv"), "--out"); }).find("does not exist"),
            std::string::npos);
  EXPECT_EQ(error_of([&] { io::check_output(at("no/such/dir/t.csv"), "--out", true); }), "");
  put(at("plain"), "x");
  EXPECT_NE(error_of([&] { io::check_output_directory(at("plain"), "--out"); }).find("is not a directory"),
            std::string::npos);
  EXPECT_NE(error_of([&] { io::check_output(at("plain/t.csv"), "--out", true); }).find("is not a directory"),
            std::string::npos);
}

// `--out results` and `--out results/sub` name folders in the working directory that do not exist yet.
TEST_F(OutputFileTest, ANewRelativeFolderInTheWorkingDirectoryIsAccepted) {
  const fs::path cwd = fs::current_path();
  fs::current_path(dir_);
  const std::string one = error_of([] { io::check_output_directory("results", "--out"); });
  const std::string two = error_of([] { io::check_output_directory("results/sub", "--out"); });
  const std::string file = error_of([] { io::check_output("results/t.csv", "--out", true); });
  put(at("plain"), "x");
  const std::string under_file = error_of([] { io::check_output_directory("plain/sub", "--out"); });
  fs::current_path(cwd);
  EXPECT_EQ(one, "");
  EXPECT_EQ(two, "");
  EXPECT_EQ(file, "");
  EXPECT_NE(under_file.find("plain is not a directory"), std::string::npos) << under_file;
}

TEST_F(OutputFileTest, RegularFileAppearsOnlyWhenComplete) {
  put(at("t.csv"), "old");
  ::chmod(at("t.csv").c_str(), 0640);
  const io::OutputTarget t = io::check_output(at("t.csv"), "--out");
  EXPECT_FALSE(t.write_through);
  {
    io::OutputFile f(t);
    EXPECT_NE(f.path(), at("t.csv"));
    put(f.path(), "half");
  }  // not committed: the temporary goes, the old file stays
  EXPECT_EQ(slurp(at("t.csv")), "old");
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
  io::write_output(t, [&](const std::string& p) { put(p, "new"); });
  EXPECT_EQ(slurp(at("t.csv")), "new");
  EXPECT_EQ(fs::status(at("t.csv")).permissions() & fs::perms::all, fs::perms(0640));
  EXPECT_EQ(std::distance(fs::directory_iterator(dir_), fs::directory_iterator()), 1);
}

TEST_F(OutputFileTest, ATemporaryNeverReplacesAnExistingPartialFile) {
  put(at("t.csv.partial"), "someone's file");
  io::write_output(io::check_output(at("t.csv"), "--out"), [&](const std::string& p) { put(p, "new"); });
  EXPECT_EQ(slurp(at("t.csv.partial")), "someone's file");
  EXPECT_EQ(slurp(at("t.csv")), "new");
}

TEST_F(OutputFileTest, SymbolicLinkIsFollowedAndSurvives) {
  fs::create_directories(dir_ / "real");
  put(at("real/target.csv"), "old");
  fs::create_symlink("real/target.csv", dir_ / "link.csv");
  fs::create_symlink("real/new.csv", dir_ / "dangling.csv");
  io::write_output(io::check_output(at("link.csv"), "--out"), [&](const std::string& p) { put(p, "via link"); });
  io::write_output(io::check_output(at("dangling.csv"), "--out"), [&](const std::string& p) { put(p, "created"); });
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "link.csv")));
  EXPECT_TRUE(fs::is_symlink(fs::symlink_status(dir_ / "dangling.csv")));
  EXPECT_EQ(slurp(at("real/target.csv")), "via link");
  EXPECT_EQ(slurp(at("real/new.csv")), "created");
}

TEST_F(OutputFileTest, DevicesAndFifosAreWrittenThrough) {
  EXPECT_TRUE(io::check_output("/dev/null", "--out").write_through);
  // As root, a null device of the test's own (a regression must not replace the system's /dev/null).
  std::string null = "/dev/null";
  if (::geteuid() == 0 && ::mknod(at("null").c_str(), S_IFCHR | 0666, makedev(1, 3)) == 0) null = at("null");
  const io::OutputTarget t = io::check_output(null, "--out");
  EXPECT_TRUE(t.write_through);
  io::write_output(t, [&](const std::string& p) {
    EXPECT_EQ(p, null);
    put(p, "gone");
  });
  struct stat st {};
  ASSERT_EQ(::stat(null.c_str(), &st), 0);
  EXPECT_TRUE(S_ISCHR(st.st_mode)) << null;

  ASSERT_EQ(::mkfifo(at("fifo").c_str(), 0600), 0);
  std::string got;
  std::thread reader([&] { got = slurp(at("fifo")); });
  io::write_output(io::check_output(at("fifo"), "--out"), [&](const std::string& p) { put(p, "through the fifo"); });
  reader.join();
  EXPECT_EQ(got, "through the fifo");
  EXPECT_TRUE(fs::is_fifo(at("fifo")));
}

TEST_F(OutputFileTest, AnOutputThatIsAnInputIsRefusedWhateverItsSpelling) {
  put(at("log.txt"), "precious");
  fs::create_hard_link(dir_ / "log.txt", dir_ / "hard.txt");
  fs::create_symlink("log.txt", dir_ / "soft.txt");
  const std::vector<io::NamedPath> inputs{{"--log", at("log.txt")}, {"--imu", ""}};
  const std::vector<std::string> spellings{at("log.txt"), at("sub/../log.txt"), at("hard.txt"), at("soft.txt"),
                                           at("./log.txt")};
  for (const std::string& out : spellings) {
    fs::create_directories(dir_ / "sub");
    const std::string msg = error_of([&] { io::check_not_inputs({io::check_output(out, "--out")}, inputs); });
    EXPECT_NE(msg.find("is the input --log"), std::string::npos) << out << ": " << msg;
  }
  EXPECT_EQ(slurp(at("log.txt")), "precious");
  EXPECT_EQ(error_of([&] { io::check_not_inputs({io::check_output(at("t.csv"), "--out")}, inputs); }), "");
  // two outputs naming one file; /dev/null may be shared
  const std::string twice = error_of([&] {
    io::check_not_inputs({io::check_output(at("t.csv"), "--out"), io::check_output(at("sub/../t.csv"), "--filtered-out")}, {});
  });
  EXPECT_NE(twice.find("are the same file"), std::string::npos) << twice;
  EXPECT_EQ(error_of([&] {
              io::check_not_inputs({io::check_output("/dev/null", "--out"), io::check_output("/dev/null", "--filtered-out")},
                                   {});
            }),
            "");
}

TEST(CsvWriterClose, AWriteErrorIsReported) {
  if (!fs::exists("/dev/full")) GTEST_SKIP() << "no /dev/full";
  io::CsvWriter w(std::string("/dev/full"), {{"a"}});
  for (int i = 0; i < 10000; ++i) w.row(1.5);
  try {
    w.close();
    FAIL() << "no error writing to /dev/full";
  } catch (const Error& e) {
    EXPECT_NE(std::string(e.what()).find("/dev/full: write error"), std::string::npos) << e.what();
  }
}
