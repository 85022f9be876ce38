// The trajectory under kill -9 at random moments while a writer appends, and the writer's lock:
// one writer at a time, readers untouched, a file removed or replaced noticed.
#include "trajectory_test_support.hpp"

namespace {

using namespace shoal::trajectory_test;

// ---- kill -9 while writing ---------------------------------------------------------------------

/// What the writer in the kill test writes as frame k: known to the reader, so every frame read
/// back can be checked exactly.
HostState kill_frame(std::int64_t k, std::size_t n) {
  HostState s;
  s.x.resize(n);
  s.y.resize(n);
  s.theta.resize(n);
  for (std::size_t i = 0; i < n; ++i) {
    s.x[i] = static_cast<double>(k) * 1e4 + static_cast<double>(i);
    s.y[i] = -static_cast<double>(k) - 0.5 * static_cast<double>(i);
    s.theta[i] = static_cast<double>((k * 31 + static_cast<std::int64_t>(i)) % 1000) / 1000.0;
  }
  s.step = 10 * k;
  s.time = 0.01 * static_cast<double>(s.step);
  return s;
}
double kill_polarization(std::int64_t k) { return static_cast<double>(k) / 7.0; }

/// The writer: a run that appends frames, writes a checkpoint every third frame, and every 20
/// appends restarts from its last checkpoint (truncate_frames, then appends again), until killed.
/// Frame k is always kill_frame(k), so the file's content stays predictable.
[[noreturn]] void run_writer(const std::string& path, std::size_t n, int created_fd) {
  try {
    shoal::create_trajectory(path, run_info(static_cast<std::int64_t>(n)), kill_frame(0, n),
                             kill_polarization(0), true);
    const char created = 1;  // tells the parent that the file is in place
    if (::write(created_fd, &created, 1) != 1) ::_exit(4);
    std::int64_t k = 0, checkpointed = 1;  // the last frame; frame_count of the last checkpoint
    for (int append = 1; append < 1000000; ++append) {
      ++k;
      shoal::append_frame(path, kill_frame(k, n), kill_polarization(k));
      if (k % 3 == 0) {
        shoal::write_checkpoint(path, Checkpoint{kill_frame(k, n), k + 1});
        checkpointed = k + 1;
      }
      if (append % 20 == 0) {
        shoal::truncate_frames(path, checkpointed);
        k = checkpointed - 1;
      }
    }
  } catch (const std::exception& error) {
    std::cerr << "writer failed: " << error.what() << "\n";
    ::_exit(3);
  }
  ::_exit(0);
}

/// What a killed file must satisfy: a plain read-only H5Fopen works; every /frames dataset reads
/// whole with the plain API, and is at least count_frames long (longer by one if an append was
/// cut short; by up to 20 if a restart's truncation was); every complete frame (count_frames of
/// them) reads back exactly; read_last_frame gives the last of them; the newest valid checkpoint
/// is one the writer finished; and a restart from it (truncate to its frame_count, append) works.
/// Returns whether the kill left an incomplete frame.
bool check_killed_file(const std::string& path, std::size_t n) {
  {
    const H5 plain = open_file(path);
    EXPECT_TRUE(plain.ok()) << "a plain read-only H5Fopen failed";
    if (!plain.ok()) return false;
  }
  const std::int64_t count = shoal::count_frames(path);
  EXPECT_GE(count, 1);
  bool torn = false;
  std::vector<std::vector<double>> values;  // in the order of frame_datasets
  for (const std::string& name : frame_datasets) {
    std::vector<hsize_t> dims;
    values.push_back(read_doubles(path, "/frames/" + name, &dims));
    const auto length = static_cast<std::int64_t>(dims[0]);
    EXPECT_TRUE(length >= count && length <= count + 20)
        << name << " has " << length << " frames, count_frames " << count;
    torn = torn || length != count;
  }
  for (std::int64_t k = 0; k < count; ++k) {
    const HostState expected = kill_frame(k, n);
    const auto row = [&](std::size_t dataset) {
      const auto begin = values[dataset].begin() + k * static_cast<std::int64_t>(n);
      return std::vector<double>(begin, begin + static_cast<std::int64_t>(n));
    };
    const bool ok = values[0][k] == static_cast<double>(expected.step) &&
                    values[1][k] == expected.time && values[2][k] == kill_polarization(k) &&
                    same_bits(row(3), expected.x) && same_bits(row(4), expected.y) &&
                    same_bits(row(5), expected.theta);
    EXPECT_TRUE(ok) << "frame " << k << " of " << count << " does not read back as written";
    if (!ok) return torn;
  }
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), kill_frame(count - 1, n)));
  EXPECT_EQ(shoal::read_run_info(path).N, static_cast<std::int64_t>(n));

  const Checkpoint checkpoint = shoal::read_checkpoint(path);
  EXPECT_GE(checkpoint.frame_count, 1);
  EXPECT_LE(checkpoint.frame_count, count);
  EXPECT_TRUE(same_state(checkpoint.state, kill_frame(checkpoint.frame_count - 1, n)));

  shoal::truncate_frames(path, checkpoint.frame_count);
  shoal::append_frame(path, kill_frame(checkpoint.frame_count, n),
                      kill_polarization(checkpoint.frame_count));
  EXPECT_EQ(shoal::count_frames(path), checkpoint.frame_count + 1);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), kill_frame(checkpoint.frame_count, n)));
  return torn;
}

TEST(TrajectoryKill, SigkillAtRandomMomentsLeavesAReadableFile) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::size_t n = 500;
  // SHOAL_TRAJECTORY_KILLS=<count> runs a longer soak.
  const char* override_kills = std::getenv("SHOAL_TRAJECTORY_KILLS");
  const int kills = override_kills != nullptr ? std::atoi(override_kills) : 30;
  std::mt19937 rng(20240611);
  std::uniform_int_distribution<int> delay_us(1000, 50000);
  int with_file = 0, torn = 0, after_made = 0, after_made_with_file = 0;
  for (int i = 0; i < kills && !HasFailure(); ++i) {
    std::cout.flush();
    std::cerr.flush();
    int created[2];
    ASSERT_EQ(::pipe(created), 0);
    const pid_t child = ::fork();
    ASSERT_GE(child, 0) << "fork failed";
    if (child == 0) {
      ::close(created[0]);
      run_writer(path, n, created[1]);
    }
    ::close(created[1]);
    // Every other kill waits until the file is made, then lands within its writes; the rest
    // land from the start, the making of the file among them. (Timed from the start alone, a
    // slow machine, or the sanitizers, made every kill land before the file existed.)
    const bool after_it_was_made = i % 2 == 1;
    if (after_it_was_made) {
      char byte = 0;
      ASSERT_EQ(::read(created[0], &byte, 1), 1) << "the writer ended before it made the file";
      ++after_made;
    }
    std::this_thread::sleep_for(std::chrono::microseconds(delay_us(rng)));
    ::kill(child, SIGKILL);
    int status = 0;
    ASSERT_EQ(::waitpid(child, &status, 0), child);
    ::close(created[0]);  // open until the writer is gone, so that its word never meets a closed pipe
    ASSERT_TRUE(WIFSIGNALED(status) && WTERMSIG(status) == SIGKILL)
        << "the writer ended before it was killed (status " << status << ")";
    // A kill before the rename leaves the temporary file (and the previous run's file, if any).
    std::error_code ignored;
    fs::remove(path + ".tmp-" + std::to_string(child), ignored);

    if (!fs::exists(path)) continue;
    ++with_file;
    if (after_it_was_made) ++after_made_with_file;
    SCOPED_TRACE("kill " + std::to_string(i));
    torn += check_killed_file(path, n) ? 1 : 0;
  }
  std::cout << "[          ] " << kills << " kills, " << with_file << " left a file, " << torn
            << " an incomplete frame\n";
  EXPECT_EQ(after_made_with_file, after_made) << "a kill after the file was made left none";
}

// ---- the writer's lock --------------------------------------------------------------------------

/// A small file, made afresh.
void make_file(const std::string& path) {
  std::mt19937_64 rng(5);
  shoal::create_trajectory(path, run_info(4), random_state(4, 0, rng), 0.5, true);
}

TEST(WriterLock, OneWriterAtATimeAndReadersUntouched) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  shoal::WriterLock::check_free(path);  // no file: free
  make_file(path);
  shoal::WriterLock::check_free(path);
  {
    const shoal::WriterLock lock(path);
    // An open-file-description lock meets another open of the file even in this process, as it
    // meets another process's.
    try {
      shoal::WriterLock second(path);
      ADD_FAILURE() << "a second writer took the lock";
    } catch (const shoal::UsageError& e) {
      EXPECT_NE(std::string(e.what()).find("is being written by another shoal process"),
                std::string::npos) << e.what();
    }
    EXPECT_THROW(shoal::WriterLock::check_free(path), shoal::UsageError);
    // The lock is not HDF5's: the holder itself, and readers, still open the file.
    EXPECT_EQ(shoal::count_frames(path), 1);
    std::mt19937_64 rng(6);
    EXPECT_NO_THROW(shoal::append_frame(path, random_state(4, 5, rng), 0.5));
    EXPECT_EQ(shoal::count_frames(path), 2);
    EXPECT_NO_THROW(lock.check_in_place());
  }
  shoal::WriterLock::check_free(path);  // released with its holder
  EXPECT_NO_THROW(shoal::WriterLock again(path));
  EXPECT_THROW(shoal::WriterLock(dir.file("missing.h5")), shoal::UsageError);
}

TEST(WriterLock, LetsItsLockGoWhereFlockCannotBeTaken) {
  // Where flock is emulated by fcntl locks (NFS), the writer's lock would keep out HDF5's flock:
  // the writer lets it go. Here an flock held elsewhere stands in for that meeting.
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_file(path);
  const int other = ::open(path.c_str(), O_RDONLY);
  ASSERT_GE(other, 0);
  ASSERT_EQ(::flock(other, LOCK_EX | LOCK_NB), 0);
  {
    const shoal::WriterLock lock(path);
    EXPECT_NO_THROW(shoal::WriterLock::check_free(path));  // let go
    EXPECT_NO_THROW(lock.check_in_place());               // still guarded
  }
  ::close(other);
  const shoal::WriterLock lock(path);  // with flock free, the lock is held
  EXPECT_THROW(shoal::WriterLock::check_free(path), shoal::UsageError);
}

TEST(WriterLock, NoticesItsFileRemovedMovedOrReplaced) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5"), other = dir.file("other.h5");
  auto expect_noticed = [&](const shoal::WriterLock& lock, const char* how) {
    try {
      lock.check_in_place();
      ADD_FAILURE() << "not noticed: " << how;
    } catch (const std::runtime_error& e) {
      EXPECT_NE(std::string(e.what()).find("was removed, moved or replaced"), std::string::npos)
          << e.what();
    }
  };
  for (const char* how : {"removed", "moved", "replaced"}) {
    make_file(path);
    const shoal::WriterLock lock(path);
    const std::string what = how;
    if (what == "removed") fs::remove(path);
    if (what == "moved") fs::rename(path, other);
    if (what == "replaced") {  // another file renamed over it, as a new run's file is
      make_file(other);
      fs::rename(other, path);
    }
    expect_noticed(lock, how);
  }
}


}  // namespace
