// Publishing a new file: of two writers of one name without replacing, exactly one succeeds and
// the other is refused, however their steps interleave (a claim of the name from the start, a
// rename that never replaces at the end).
#include "shoal/io/atomic_file.hpp"

#include <gtest/gtest.h>
#include <sys/wait.h>
#include <unistd.h>

#include <filesystem>
#include <fstream>
#include <sstream>
#include <string>
#include <vector>

#include "shoal/io/trajectory.hpp"

namespace {

namespace fs = std::filesystem;
using shoal::detail::AlreadyExists;
using shoal::detail::BeingWritten;
using shoal::detail::Claim;
using shoal::detail::Existing;
using shoal::detail::write_atomically;

class Publish : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() /
           ("shoal-publish-" + std::to_string(::getpid()) + "-" +
            ::testing::UnitTest::GetInstance()->current_test_info()->name());
    fs::remove_all(dir_);
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string path(const std::string& name) const { return (dir_ / name).string(); }
  static void write(const std::string& file, const std::string& text) {
    std::ofstream(file, std::ios::binary) << text;
  }
  static std::string text(const std::string& file) {
    std::ifstream in(file, std::ios::binary);
    std::stringstream s;
    s << in.rdbuf();
    return s.str();
  }
  std::vector<std::string> names() const {
    std::vector<std::string> out;
    for (const auto& e : fs::directory_iterator(dir_)) out.push_back(e.path().filename().string());
    return out;
  }
  fs::path dir_;
};

TEST_F(Publish, a_second_claim_of_a_name_is_refused_while_the_first_lives) {
  const std::string out = path("a.h5");
  {
    Claim first(out, Existing::refuse);
    EXPECT_THROW(Claim(out, Existing::refuse), BeingWritten);
    EXPECT_THROW(Claim(out, Existing::replace), BeingWritten);  // --overwrite waits its turn
    write(first.temporary(), "first");
    first.publish();
  }
  EXPECT_EQ(text(out), "first");
  EXPECT_THROW(Claim(out, Existing::refuse), AlreadyExists);  // finished: the same refusal
  {
    Claim again(out, Existing::replace);
    write(again.temporary(), "again");
    again.publish();
  }
  EXPECT_EQ(text(out), "again");
  EXPECT_EQ(names(), std::vector<std::string>{"a.h5"});
}

TEST_F(Publish, the_rename_never_replaces_a_file_that_appeared_after_the_claim) {
  // A writer that does not claim (a script, an older shoal) makes the file while ours is written:
  // publishing refuses, keeps that file, and removes our temporary.
  const std::string out = path("a.h5");
  {
    Claim claim(out, Existing::refuse);
    write(claim.temporary(), "ours");
    write(out, "theirs");
    EXPECT_THROW(claim.publish(), AlreadyExists);
  }
  EXPECT_EQ(text(out), "theirs");
  EXPECT_EQ(names(), std::vector<std::string>{"a.h5"});
}

TEST_F(Publish, a_temporary_that_a_killed_writer_left_is_taken_over) {
  const std::string out = path("a.h5");
  write(shoal::detail::claimed_temporary_path(out), "half a file from a kill -9");
  write_atomically(out, [](const std::string& t) { write(t, "whole"); }, Existing::refuse);
  EXPECT_EQ(text(out), "whole");
  EXPECT_EQ(names(), std::vector<std::string>{"a.h5"});
}

TEST_F(Publish, of_writers_racing_for_one_name_exactly_one_wins) {
  // Eight processes released at once (a pipe closed under them) each write their own text to one
  // name; rounds of it, so that their steps interleave every way the scheduler finds. Before the
  // claim every one of them renamed its file into place and reported success.
  const std::string out = path("race.json");
  constexpr int writers = 8, rounds = 30;
  for (int round = 0; round < rounds; ++round) {
    int start[2];
    ASSERT_EQ(::pipe(start), 0);
    std::vector<pid_t> children;
    for (int w = 0; w < writers; ++w) {
      const pid_t child = ::fork();
      ASSERT_GE(child, 0);
      if (child == 0) {
        ::close(start[1]);
        char byte;
        while (::read(start[0], &byte, 1) > 0) {
        }
        try {
          write_atomically(out, [&](const std::string& t) { write(t, "writer " + std::to_string(w)); },
                           Existing::refuse);
          ::_exit(0);
        } catch (const BeingWritten&) {
          ::_exit(3);
        } catch (const AlreadyExists&) {
          ::_exit(3);
        } catch (...) {
          ::_exit(4);
        }
      }
      children.push_back(child);
    }
    ::close(start[0]);
    ::close(start[1]);  // go
    int won = 0, refused = 0;
    for (const pid_t child : children) {
      int status = 0;
      ASSERT_EQ(::waitpid(child, &status, 0), child);
      ASSERT_TRUE(WIFEXITED(status)) << "round " << round;
      won += WEXITSTATUS(status) == 0 ? 1 : 0;
      refused += WEXITSTATUS(status) == 3 ? 1 : 0;
    }
    ASSERT_EQ(won, 1) << "round " << round;
    ASSERT_EQ(refused, writers - 1) << "round " << round;
    EXPECT_EQ(text(out).rfind("writer ", 0), 0u) << "round " << round;
    ASSERT_EQ(names(), std::vector<std::string>{"race.json"}) << "round " << round;
    fs::remove(out);
  }
}

TEST_F(Publish, a_new_trajectory_without_overwrite_is_refused_while_another_is_being_made) {
  // shoal run's create_trajectory publishes through the same claim.
  const std::string out = path("run.h5");
  shoal::RunInfo info;
  info.N = 2;
  info.T = 1;
  shoal::HostState s;
  s.x = {0.0, 1.0};
  s.y = {0.0, 0.0};
  s.theta = {0.0, 0.0};
  {
    const Claim other(out, Existing::refuse);
    try {
      shoal::create_trajectory(out, info, s, 1.0, false);
      ADD_FAILURE() << "created a trajectory another process was making";
    } catch (const shoal::TrajectoryError& e) {
      EXPECT_NE(std::string(e.what()).find("another process is writing it"), std::string::npos)
          << e.what();
    }
  }
  EXPECT_FALSE(fs::exists(out));
  shoal::create_trajectory(out, info, s, 1.0, false);
  EXPECT_TRUE(fs::exists(out));
}

}  // namespace
