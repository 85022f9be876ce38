// The trajectory's /checkpoint: what a bit-exact restart needs, in two slots written in turn,
// each sealed by a checksum written after its data is on disk, so that a kill while one is
// written leaves the other valid. The slots' storage is allocated when the file is created, so
// that a checkpoint is written in place and allocates nothing.
#include "trajectory_layout.hpp"

#include <limits>
#include <utility>

namespace shoal {
namespace detail {
namespace {

/// 64-bit FNV-1a over the native (little-endian) bytes of the checkpoint: x, y, theta, step, time,
/// frame_count, and the order where it has one (so that a checkpoint without one, from an older
/// file, sums as it always did).
std::uint64_t checksum(const Checkpoint& checkpoint) {
  std::uint64_t hash = 14695981039346656037ull;
  const auto add = [&hash](const void* data, std::size_t bytes) {
    const auto* p = static_cast<const unsigned char*>(data);
    for (std::size_t i = 0; i < bytes; ++i) hash = (hash ^ p[i]) * 1099511628211ull;
  };
  for (const std::vector<double>* v : coordinates(checkpoint.state))
    add(v->data(), v->size() * sizeof(double));
  add(&checkpoint.state.step, sizeof checkpoint.state.step);
  add(&checkpoint.state.time, sizeof checkpoint.state.time);
  add(&checkpoint.frame_count, sizeof checkpoint.frame_count);
  add(checkpoint.order.data(), checkpoint.order.size() * sizeof(std::int64_t));
  return hash;
}

std::string slot_path(std::size_t slot) {
  return std::string(checkpoint_group) + "/" + slot_names[slot];
}

/// A checkpoint dataset: fixed size, contiguous, its storage allocated now, so that a checkpoint
/// is written in place and allocates nothing.
Id create_slot_dataset(hid_t file, const std::string& name, hsize_t n,
                       hid_t type = H5T_IEEE_F64LE) {
  const Id dcpl = object_properties(H5P_DATASET_CREATE);
  check(H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS), "cannot set the layout of " + name);
  check(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), "cannot set allocation of " + name);
  const Id space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, "cannot make a dataspace");
  return checked(H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT,
                            dcpl.get(), H5P_DEFAULT),
                 H5Dclose, "cannot create " + name);
}

}  // namespace

/// Writes a checkpoint into an open slot: the data first, flushed, then the checksum that makes
/// it valid, so that on disk a valid checksum never comes with partly written data.
void write_slot(hid_t file, std::size_t slot, const Checkpoint& given) {
  const std::string group_name = slot_path(slot);
  const Id group = open_group(file, group_name);
  // The order is always written (the identity where none is given), so that a slot read back
  // sums to its checksum whatever an older checkpoint left in it. A slot of a file from before
  // the order gets its dataset now.
  Checkpoint checkpoint = given;
  const std::size_t n = checkpoint.state.size();
  if (checkpoint.order.empty()) {
    checkpoint.order.resize(n);
    for (std::size_t i = 0; i < n; ++i) checkpoint.order[i] = std::int64_t(i);
  }
  if (checkpoint.order.size() != n) fail("the checkpoint's order does not have N entries");
  {
    const std::string name = group_name + "/order";
    const Id dataset = has_object(file, name) ? open_dataset(file, name)
                                              : create_slot_dataset(file, name, n, H5T_STD_I64LE);
    const std::vector<hsize_t> dims = extent(dataset.get(), name);
    if (dims.size() != 1 || dims[0] != n)
      fail("the checkpoint has " + std::to_string(n) + " swimmers but " + name + " does not");
    write_all(dataset.get(), name, checkpoint.order);
  }
  const auto values = coordinates(checkpoint.state);
  for (std::size_t c = 0; c < values.size(); ++c) {
    const std::string name = group_name + "/" + coordinate_names[c];
    const Id dataset = open_dataset(file, name);
    const std::vector<hsize_t> dims = extent(dataset.get(), name);
    if (dims.size() != 1 || dims[0] != values[c]->size())
      fail("the checkpoint has " + std::to_string(values[c]->size()) + " swimmers but " + name +
           " does not");
    write_all(dataset.get(), name, *values[c]);
  }
  write_attribute(group.get(), "step", checkpoint.state.step);
  write_attribute(group.get(), "time", checkpoint.state.time);
  write_attribute(group.get(), "frame_count", checkpoint.frame_count);
  // Files from before the attribute lack it: there nothing is added (an interrupted checkpoint
  // then takes the older slot, as it always did).
  if (H5Aexists(group.get(), "interrupted") > 0)
    write_attribute(group.get(), "interrupted", std::int64_t{checkpoint.interrupted});
  flush(file);
  write_attribute(group.get(), "checksum", checksum(checkpoint));
}

namespace {

/// Reads a slot; fails (with the reason) if it is unreadable or its checksum does not hold.
Checkpoint read_slot(hid_t file, std::size_t slot) {
  const std::string group_name = slot_path(slot);
  const Id group = open_group(file, group_name);
  Checkpoint checkpoint;
  const auto values = coordinates(checkpoint.state);
  for (std::size_t c = 0; c < values.size(); ++c) {
    const std::string name = group_name + "/" + coordinate_names[c];
    *values[c] = read_all_1d<double>(open_dataset(file, name).get(), name);
  }
  checked_size(checkpoint.state);
  checkpoint.state.step = read_int64(group.get(), "step");
  checkpoint.state.time = read_double(group.get(), "time");
  checkpoint.frame_count = read_int64(group.get(), "frame_count");
  if (H5Aexists(group.get(), "interrupted") > 0)
    checkpoint.interrupted = read_int64(group.get(), "interrupted") != 0;
  const std::string order = group_name + "/order";
  if (has_object(file, order)) {
    const Id dataset = open_dataset(file, order);
    require_numeric(dataset.get(), order);
    checkpoint.order = read_all_1d<std::int64_t>(dataset.get(), order);
    if (checkpoint.order.size() != checkpoint.state.size())
      fail(order + " does not have one entry per swimmer");
  }
  if (read_uint64(group.get(), "checksum") != checksum(checkpoint))
    fail(group_name + ": checksum mismatch");
  return checkpoint;
}

/// The slot's step, or the lowest value if it cannot be read (such a slot is the one to replace).
std::int64_t slot_step(hid_t file, std::size_t slot) {
  try {
    return read_int64(open_group(file, slot_path(slot)).get(), "step");
  } catch (const Problem&) {
    return std::numeric_limits<std::int64_t>::min();
  }
}

}  // namespace

void create_checkpoint_slots(hid_t file, hsize_t n) {
  create_group(file, checkpoint_group);
  for (std::size_t slot = 0; slot < slot_names.size(); ++slot) {
    const Id group = create_group(file, slot_path(slot));
    for (std::size_t c = 0; c < coordinate_names.size(); ++c) {
      const Id dataset =
          create_slot_dataset(file, slot_path(slot) + "/" + coordinate_names[c], n);
      const FrameDataset& like = frame_datasets[x_index + c];
      describe(dataset.get(), like.units,
               c == 2 ? "heading angle of each swimmer at the checkpoint's step"
                      : "position of each swimmer at the checkpoint's step");
    }
    const Id order = create_slot_dataset(file, slot_path(slot) + "/order", n,
                                         H5T_STD_I64LE);
    describe(order.get(), "1",
             "the swimmer (its index in the frames) in each slot of the simulation's spatial "
             "order at the checkpoint's step");
    // An empty slot: its checksum does not hold, so it is the first one written.
    write_attribute(group.get(), "step", std::int64_t{-1});
    write_attribute(group.get(), "time", 0.0);
    write_attribute(group.get(), "frame_count", std::int64_t{0});
    write_attribute(group.get(), "interrupted", std::int64_t{0});
    write_attribute(group.get(), "checksum", std::uint64_t{0});
  }
}

}  // namespace detail

using namespace detail;

void write_checkpoint(const std::string& path, const Checkpoint& checkpoint) {
  guarded("write a checkpoint to", path, [&] {
    checked_size(checkpoint.state);
    Id file = open_file(path, H5F_ACC_RDWR);
    // Replace the older slot, unless the newer one is damaged (then the older is all there is)
    // or holds an interrupted checkpoint, which the run's next checkpoint replaces: so the slots
    // take the turns they take in a run that was never interrupted. The other slot stays valid.
    const std::size_t newer = slot_step(file.get(), 1) > slot_step(file.get(), 0) ? 1 : 0;
    std::size_t target = 1 - newer;
    try {
      if (read_slot(file.get(), newer).interrupted) target = newer;
    } catch (const Problem&) {
      target = newer;
    }
    write_slot(file.get(), target, checkpoint);
    finish_writing(file);
  });
}

Checkpoint read_checkpoint(const std::string& path) {
  return guarded("read a checkpoint from", path, [&] {
    const Id file = open_file(path, H5F_ACC_RDONLY);
    if (!has_object(file.get(), checkpoint_group)) fail("no /checkpoint group");
    std::vector<Checkpoint> valid;
    std::string problems;
    for (std::size_t slot = 0; slot < slot_names.size(); ++slot) {
      try {
        valid.push_back(read_slot(file.get(), slot));
      } catch (const Problem& problem) {
        problems += std::string(problems.empty() ? "" : "; ") + problem.what();
      }
    }
    if (valid.empty()) fail("no valid checkpoint (" + problems + ")");
    const bool second_is_newer = valid.size() == 2 && valid[1].state.step > valid[0].state.step;
    return std::move(valid[second_is_newer ? 1 : 0]);
  });
}

}  // namespace shoal
