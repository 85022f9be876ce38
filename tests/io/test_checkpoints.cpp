// The trajectory's checkpoints: the newest valid slot wins, a damaged or interrupted one is
// skipped, a changed attribute invalidates it.
#include "trajectory_test_support.hpp"

namespace {

using namespace shoal::trajectory_test;

// ---- checkpoints -------------------------------------------------------------------------------

/// The slot whose step attribute is `step`.
std::string slot_with_step(const std::string& path, std::int64_t step) {
  for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"})
    if (read_attribute<std::int64_t>(path, slot, "step", H5T_NATIVE_INT64) == step) return slot;
  return "<none>";
}

void overwrite_with_garbage(const std::string& path, const std::string& dataset_name) {
  const H5 file = open_file(path, H5F_ACC_RDWR);
  const H5 dataset(H5Dopen2(file.get(), dataset_name.c_str(), H5P_DEFAULT), H5Dclose);
  ASSERT_TRUE(dataset.ok()) << dataset_name;
  std::vector<double> garbage(dims_of(dataset.get())[0], 12345.678);
  ASSERT_GE(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                     garbage.data()),
            0);
}

TEST(TrajectoryCheckpoint, NewestValidSlotWinsAndADamagedOneIsSkipped) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::size_t n = 11;
  make_trajectory(path, n, 3);
  std::mt19937_64 rng(5);
  const Checkpoint first{random_state(n, 100, rng), 2};
  const Checkpoint second{random_state(n, 200, rng), 3};
  shoal::write_checkpoint(path, first);
  shoal::write_checkpoint(path, second);

  Checkpoint c = shoal::read_checkpoint(path);
  EXPECT_TRUE(same_state(c.state, second.state));
  EXPECT_EQ(c.frame_count, 3);
  const std::string first_slot = slot_with_step(path, 100);
  const std::string second_slot = slot_with_step(path, 200);
  ASSERT_NE(first_slot, second_slot) << "the second checkpoint replaced the first";

  overwrite_with_garbage(path, second_slot + "/x");
  c = shoal::read_checkpoint(path);
  EXPECT_TRUE(same_state(c.state, first.state)) << "the damaged newest slot was not skipped";
  EXPECT_EQ(c.frame_count, 2);

  // The next checkpoint replaces the damaged slot, not the one valid checkpoint.
  const Checkpoint third{random_state(n, 300, rng), 3};
  shoal::write_checkpoint(path, third);
  EXPECT_EQ(slot_with_step(path, 300), second_slot);
  EXPECT_TRUE(same_state(shoal::read_checkpoint(path).state, third.state));

  overwrite_with_garbage(path, first_slot + "/theta");
  overwrite_with_garbage(path, second_slot + "/y");
  const std::string message = error_of([&] { shoal::read_checkpoint(path); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("no valid checkpoint"), std::string::npos) << message;
}

TEST(TrajectoryCheckpoint, AnInterruptedCheckpointIsReplacedNextSoTheSlotsTakeTheirUsualTurns) {
  // Frame 0's checkpoint is in slot0; an uninterrupted run then writes steps 10, 20, 30 into
  // slot1, slot0, slot1. A run interrupted at step 15 writes an extra checkpoint there; its
  // restart's checkpoints must still land where the uninterrupted run's did.
  ScratchDir dir;
  const std::string straight = dir.file("straight.h5"), interrupted = dir.file("interrupted.h5");
  const std::size_t n = 6;
  make_trajectory(straight, n, 1);
  make_trajectory(interrupted, n, 1);
  std::mt19937_64 rng(4);
  std::vector<Checkpoint> regular;
  for (const std::int64_t step : {10, 20, 30}) regular.push_back({random_state(n, step, rng), 1});
  Checkpoint stop{random_state(n, 15, rng), 1};
  stop.interrupted = true;
  for (const Checkpoint& c : regular) shoal::write_checkpoint(straight, c);
  shoal::write_checkpoint(interrupted, regular[0]);
  shoal::write_checkpoint(interrupted, stop);
  EXPECT_EQ(slot_with_step(interrupted, 15), "/checkpoint/slot0") << "the older slot";
  EXPECT_EQ(slot_with_step(interrupted, 10), "/checkpoint/slot1") << "kept: the last regular one";
  const Checkpoint resumed = shoal::read_checkpoint(interrupted);
  EXPECT_EQ(resumed.state.step, 15);
  EXPECT_TRUE(resumed.interrupted);
  shoal::write_checkpoint(interrupted, regular[1]);
  EXPECT_EQ(slot_with_step(interrupted, 20), "/checkpoint/slot0") << "replaced the interrupted one";
  EXPECT_EQ(slot_with_step(interrupted, 10), "/checkpoint/slot1");
  EXPECT_FALSE(shoal::read_checkpoint(interrupted).interrupted);
  shoal::write_checkpoint(interrupted, regular[2]);
  for (const std::int64_t step : {20, 30})
    EXPECT_EQ(slot_with_step(interrupted, step), slot_with_step(straight, step)) << step;
  for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"})
    EXPECT_EQ(read_attribute<std::int64_t>(interrupted, slot, "interrupted", H5T_NATIVE_INT64), 0)
        << slot;
}

TEST(TrajectoryCheckpoint, ChangedAttributeInvalidatesTheSlot) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 4, 2);
  std::mt19937_64 rng(8);
  shoal::write_checkpoint(path, Checkpoint{random_state(4, 10, rng), 2});
  const std::string slot = slot_with_step(path, 10);
  {
    const H5 file = open_file(path, H5F_ACC_RDWR);
    const H5 group(H5Gopen2(file.get(), slot.c_str(), H5P_DEFAULT), H5Gclose);
    const H5 attribute(H5Aopen(group.get(), "frame_count", H5P_DEFAULT), H5Aclose);
    const std::int64_t wrong = 1;
    ASSERT_GE(H5Awrite(attribute.get(), H5T_NATIVE_INT64, &wrong), 0);
  }
  EXPECT_EQ(shoal::read_checkpoint(path).state.step, 0) << "fell back to frame 0's checkpoint";
}


}  // namespace
