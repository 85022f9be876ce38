// The HDF5 trajectory's writer: the layout users' scripts rely on, exact round trips, creation,
// appending, truncation, and frames written whole (shoal import's file).
#include "trajectory_test_support.hpp"

namespace {

using namespace shoal::trajectory_test;

// ---- round trip and layout ---------------------------------------------------------------------

TEST(TrajectoryRoundTrip, EveryDatasetAndAttributeBitForBit) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::size_t n = 37;
  const Written w = make_trajectory(path, n, 6);

  std::vector<hsize_t> dims;
  for (auto [name, member] : {std::pair{"x", &HostState::x}, std::pair{"y", &HostState::y},
                              std::pair{"theta", &HostState::theta}}) {
    EXPECT_TRUE(same_bits(read_doubles(path, std::string("/frames/") + name, &dims),
                          w.matrix(member)))
        << name;
    EXPECT_EQ(dims, (std::vector<hsize_t>{6, n})) << name;
  }
  std::vector<std::int64_t> steps;
  std::vector<double> times;
  for (const HostState& f : w.frames) {
    steps.push_back(f.step);
    times.push_back(f.time);
  }
  EXPECT_EQ(read_int64s(path, "/frames/step"), steps);
  EXPECT_TRUE(same_bits(read_doubles(path, "/frames/time"), times));
  EXPECT_TRUE(same_bits(read_doubles(path, "/frames/polarization"), w.polarization));

  const RunInfo expected = run_info(static_cast<std::int64_t>(n));
  const RunInfo info = shoal::read_run_info(path);
  EXPECT_EQ(info.N, expected.N);
  EXPECT_EQ(info.params.I_a, expected.params.I_a);
  EXPECT_EQ(info.params.I_n, expected.params.I_n);
  EXPECT_EQ(info.params.I_f, expected.params.I_f);
  EXPECT_EQ(info.params.gamma, expected.params.gamma);
  EXPECT_EQ(info.params.dt, expected.params.dt);
  EXPECT_EQ(info.seed, expected.seed);
  EXPECT_EQ(info.shoal_version, expected.shoal_version);
  EXPECT_EQ(info.save_every, expected.save_every);
  EXPECT_EQ(info.checkpoint_every, expected.checkpoint_every);
  EXPECT_EQ(info.T, expected.T);

  EXPECT_EQ(shoal::count_frames(path), 6);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), w.frames.back()));
}

TEST(TrajectoryLayout, NamesRanksTypesAndChunks) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const hsize_t n = 5;
  make_trajectory(path, n, 3);
  const H5 file = open_file(path);
  ASSERT_TRUE(file.ok());

  // Root attributes: name, type class, size, signedness.
  struct AttributeSpec {
    const char* name;
    H5T_class_t type_class;
    std::size_t size;  // 0: a string, any size
    H5T_sign_t sign;
  };
  for (const AttributeSpec& spec : std::vector<AttributeSpec>{
           {"format", H5T_STRING, 0, H5T_SGN_ERROR},
           {"format_version", H5T_INTEGER, 8, H5T_SGN_2},
           {"N", H5T_INTEGER, 8, H5T_SGN_2},
           {"I_a", H5T_FLOAT, 8, H5T_SGN_ERROR},
           {"I_n", H5T_FLOAT, 8, H5T_SGN_ERROR},
           {"I_f", H5T_FLOAT, 8, H5T_SGN_ERROR},
           {"gamma", H5T_FLOAT, 8, H5T_SGN_ERROR},
           {"dt", H5T_FLOAT, 8, H5T_SGN_ERROR},
           {"seed", H5T_INTEGER, 8, H5T_SGN_NONE},
           {"shoal_version", H5T_STRING, 0, H5T_SGN_ERROR},
           {"save_every", H5T_INTEGER, 8, H5T_SGN_2},
           {"checkpoint_every", H5T_INTEGER, 8, H5T_SGN_2},
           {"T", H5T_FLOAT, 8, H5T_SGN_ERROR}}) {
    ASSERT_GT(H5Aexists(file.get(), spec.name), 0) << spec.name;
    const H5 attribute(H5Aopen(file.get(), spec.name, H5P_DEFAULT), H5Aclose);
    const H5 type(H5Aget_type(attribute.get()), H5Tclose);
    EXPECT_EQ(H5Tget_class(type.get()), spec.type_class) << spec.name;
    if (spec.size != 0) {
      EXPECT_EQ(H5Tget_size(type.get()), spec.size) << spec.name;
    }
    if (spec.type_class == H5T_INTEGER) {
      EXPECT_EQ(H5Tget_sign(type.get()), spec.sign) << spec.name;
    }
  }
  EXPECT_EQ(read_attribute<std::int64_t>(path, "/", "format_version", H5T_NATIVE_INT64), 1);
  EXPECT_EQ(read_attribute<std::int64_t>(path, "/", "N", H5T_NATIVE_INT64), 5);

  for (const std::string& name : frame_datasets) {
    const std::string full = "/frames/" + name;
    const H5 dataset(H5Dopen2(file.get(), full.c_str(), H5P_DEFAULT), H5Dclose);
    ASSERT_TRUE(dataset.ok()) << full;
    const bool is_matrix = name == "x" || name == "y" || name == "theta";
    std::vector<hsize_t> max_dims;
    const std::vector<hsize_t> dims = dims_of(dataset.get(), &max_dims);
    const std::vector<hsize_t> expected_dims =
        is_matrix ? std::vector<hsize_t>{3, n} : std::vector<hsize_t>{3};
    EXPECT_EQ(dims, expected_dims) << full;
    EXPECT_EQ(max_dims[0], H5S_UNLIMITED) << full;
    if (is_matrix) {
      EXPECT_EQ(max_dims[1], n) << full;
    }

    const H5 type(H5Dget_type(dataset.get()), H5Tclose);
    EXPECT_EQ(H5Tget_class(type.get()), name == "step" ? H5T_INTEGER : H5T_FLOAT) << full;
    EXPECT_EQ(H5Tget_size(type.get()), 8u) << full;
    const hid_t native = name == "step" ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE;
    EXPECT_GT(H5Tequal(type.get(), native), 0) << full;

    const H5 dcpl(H5Dget_create_plist(dataset.get()), H5Pclose);
    ASSERT_EQ(H5Pget_layout(dcpl.get()), H5D_CHUNKED) << full;
    hsize_t chunk[2] = {0, 0};
    ASSERT_EQ(H5Pget_chunk(dcpl.get(), 2, chunk), is_matrix ? 2 : 1) << full;
    if (is_matrix) {
      EXPECT_EQ(chunk[0], 1u) << full << ": one frame per chunk row";
      EXPECT_EQ(chunk[1], n) << full;
    } else {
      EXPECT_GE(chunk[0], 64u) << full;
    }
  }

  for (const char* slot : {"/checkpoint/slot0", "/checkpoint/slot1"}) {
    const H5 group(H5Gopen2(file.get(), slot, H5P_DEFAULT), H5Gclose);
    ASSERT_TRUE(group.ok()) << slot;
    for (const char* name : {"x", "y", "theta"}) {
      const H5 dataset(H5Dopen2(group.get(), name, H5P_DEFAULT), H5Dclose);
      ASSERT_TRUE(dataset.ok()) << slot << "/" << name;
      EXPECT_EQ(dims_of(dataset.get()), std::vector<hsize_t>{n});
      const H5 type(H5Dget_type(dataset.get()), H5Tclose);
      EXPECT_GT(H5Tequal(type.get(), H5T_NATIVE_DOUBLE), 0);
    }
    for (const char* name : {"step", "time", "frame_count", "checksum"})
      EXPECT_GT(H5Aexists(group.get(), name), 0) << slot << " @" << name;
  }
}

/// A string attribute of object `object` in file `path`, as h5py would read it: variable-length,
/// UTF-8 (h5py gives a str; a fixed-length ASCII string comes back as bytes).
TEST(TrajectoryLayout, EveryDatasetHasUnitsAndADescription) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 4, 2);
  std::vector<std::string> datasets;
  for (const std::string& name : frame_datasets) datasets.push_back("/frames/" + name);
  for (const char* slot : {"slot0", "slot1"})
    for (const char* name : {"x", "y", "theta"})
      datasets.push_back(std::string("/checkpoint/") + slot + "/" + name);
  for (const std::string& name : datasets) {
    const std::string units = string_attribute(path, name, "units");
    const std::string description = string_attribute(path, name, "description");
    EXPECT_FALSE(units.empty() || units[0] == '(') << name << ": " << units;
    EXPECT_GT(description.size(), 10u) << name << ": " << description;
    EXPECT_EQ(description.find('\n'), std::string::npos) << name << ": one line";
  }
  EXPECT_EQ(string_attribute(path, "/frames/theta", "units"), "rad");
  EXPECT_EQ(string_attribute(path, "/frames/x", "units"), "model length");
  EXPECT_EQ(string_attribute(path, "/frames/time", "units"), "model time");
  EXPECT_EQ(string_attribute(path, "/", "format"), "shoal-trajectory");
}

TEST(TrajectoryInit, TheSourceAndTheSeedOriginAreRecordedAndReadBack) {
  ScratchDir dir;
  const std::string source = dir.file("source.h5"), path = dir.file("run.h5");
  const Written w = make_trajectory(source, 5, 3);
  const shoal::InitialFrame initial = shoal::read_initial_frame(source);
  EXPECT_TRUE(same_state(initial.state, w.frames.back()));
  EXPECT_EQ(initial.source.frame, 2);
  EXPECT_EQ(initial.source.step, w.frames.back().step);
  EXPECT_TRUE(initial.source.has_seed);
  EXPECT_EQ(initial.source.seed, run_info(5).seed);

  RunInfo info = run_info(5);
  info.init = initial.source;
  info.init.file = source;
  info.init.file_given = "../there/source.h5";
  info.seed = shoal::init_seed_for(initial.source.seed, initial.source.step);
  info.seed_origin = "derived";
  shoal::create_trajectory(path, info, initial.state, 0.5, false);
  const RunInfo back = shoal::read_run_info(path);
  EXPECT_EQ(back.init.file, source);
  EXPECT_EQ(back.init.file_given, "../there/source.h5");  // as given (init_file_given)
  EXPECT_EQ(back.init.frame, 2);
  EXPECT_EQ(back.init.step, initial.source.step);
  EXPECT_EQ(back.init.time, initial.source.time);
  EXPECT_EQ(back.init.seed, initial.source.seed);
  EXPECT_EQ(back.seed_origin, "derived");
  // A file without the record (the source itself, made without --init) reads as before.
  EXPECT_TRUE(shoal::read_run_info(source).init.file.empty());
  // Fresh noise: the derived seed differs from the source's and from its neighbours' steps.
  EXPECT_NE(info.seed, initial.source.seed);
  EXPECT_NE(shoal::init_seed_for(1, 100), shoal::init_seed_for(1, 101));
  EXPECT_NE(shoal::init_seed_for(1, 100), shoal::init_seed_for(2, 100));
  EXPECT_EQ(shoal::init_seed_for(1, 100), shoal::init_seed_for(1, 100));
}

TEST(TrajectoryLayout, LargeNIsSplitIntoBoundedChunks) {
  ScratchDir dir;
  const std::string path = dir.file("big.h5");
  const std::size_t n = 300001;
  HostState s;
  s.x.assign(n, 1.0);
  s.y.assign(n, 2.0);
  s.theta.assign(n, 3.0);
  shoal::create_trajectory(path, run_info(static_cast<std::int64_t>(n)), s, 0.5, false);
  s.x[n - 1] = -7.0;  // in the last (edge) chunk
  shoal::append_frame(path, s, 0.25);

  const H5 file = open_file(path);
  const H5 dataset(H5Dopen2(file.get(), "/frames/x", H5P_DEFAULT), H5Dclose);
  const H5 dcpl(H5Dget_create_plist(dataset.get()), H5Pclose);
  hsize_t chunk[2] = {0, 0};
  ASSERT_EQ(H5Pget_chunk(dcpl.get(), 2, chunk), 2);
  EXPECT_EQ(chunk[0], 1u);
  EXPECT_LE(chunk[1], 131072u);
  EXPECT_GE(chunk[1] * 3, n);  // three equal chunks, not a tiny remainder
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), s));
}

// ---- creation ----------------------------------------------------------------------------------

TEST(TrajectoryCreate, RefusesAnExistingFileUnlessOverwrite) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 8, 2);
  const std::string before = file_bytes(path);

  std::mt19937_64 rng(99);
  const HostState other = random_state(3, 0, rng);
  const std::string message =
      error_of([&] { shoal::create_trajectory(path, run_info(3), other, 0.1, false); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("exists"), std::string::npos) << message;
  EXPECT_NE(message.find("--overwrite"), std::string::npos) << message;
  EXPECT_EQ(file_bytes(path), before) << "the refused create changed the file";

  shoal::create_trajectory(path, run_info(3), other, 0.1, true);
  EXPECT_EQ(shoal::read_run_info(path).N, 3);
  EXPECT_EQ(shoal::count_frames(path), 1);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), other));
  EXPECT_EQ(dir.entries(), std::vector<std::string>{"run.h5"}) << "a temporary file was left";
}

TEST(TrajectoryCreate, RejectsAStateOfTheWrongSizeAndLeavesNothing) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  std::mt19937_64 rng(1);
  const HostState s = random_state(4, 0, rng);
  const std::string message =
      error_of([&] { shoal::create_trajectory(path, run_info(5), s, 0.0, false); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_TRUE(dir.entries().empty());

  // A directory that does not exist: HDF5 cannot create the temporary file.
  const std::string nowhere = dir.file("missing/run.h5");
  EXPECT_NE(error_of([&] { shoal::create_trajectory(nowhere, run_info(4), s, 0.0, false); })
                .find(nowhere),
            std::string::npos);
}

TEST(TrajectoryCreate, FreshFileHoldsFrameZeroAsItsCheckpoint) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const Written w = make_trajectory(path, 6, 1);
  const Checkpoint c = shoal::read_checkpoint(path);
  EXPECT_EQ(c.frame_count, 1);
  EXPECT_TRUE(same_state(c.state, w.frames[0]));
}

// ---- appending ---------------------------------------------------------------------------------

TEST(TrajectoryAppend, RejectsAStateOfTheWrongSize) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 6, 2);
  std::mt19937_64 rng(3);
  const std::string message =
      error_of([&] { shoal::append_frame(path, random_state(7, 0, rng), 0.0); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find("N = 6"), std::string::npos) << message;
  EXPECT_EQ(shoal::count_frames(path), 2);
}

TEST(TrajectoryAppend, ExtendedButUnwrittenFrameIsNotCountedAndIsRewritten) {
  // What a kill between extending the datasets and writing the frame leaves: every extent one
  // longer, no data (no chunk) for the new frame.
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::size_t n = 6;
  const Written w = make_trajectory(path, n, 3);
  {
    const H5 file = open_file(path, H5F_ACC_RDWR);
    for (const std::string& name : frame_datasets) {
      const H5 dataset(H5Dopen2(file.get(), ("/frames/" + name).c_str(), H5P_DEFAULT), H5Dclose);
      std::vector<hsize_t> dims = dims_of(dataset.get());
      dims[0] = 4;
      ASSERT_GE(H5Dset_extent(dataset.get(), dims.data()), 0) << name;
    }
  }
  EXPECT_EQ(shoal::count_frames(path), 3);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), w.frames[2]));

  std::mt19937_64 rng(4);
  const HostState next = random_state(n, 30, rng);
  shoal::append_frame(path, next, 0.75);
  EXPECT_EQ(shoal::count_frames(path), 4);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), next));
  EXPECT_EQ(read_doubles(path, "/frames/polarization").back(), 0.75);
}

TEST(TrajectoryRead, ExtentsBeyondWhatTheFileHoldsAreRefusedNotCountedOneByOne) {
  // A damaged (or hostile) file may claim any extent: here 2^40 frames with no chunk behind them.
  // The frame count used to step back one frame at a time from 2^40 (a hang), and the series
  // reads to allocate 2^40 doubles (std::bad_alloc, exit 1); now every reader refuses the file.
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 4, 2);
  {
    const H5 file = open_file(path, H5F_ACC_RDWR);
    for (const std::string& name : frame_datasets) {
      const H5 dataset(H5Dopen2(file.get(), ("/frames/" + name).c_str(), H5P_DEFAULT), H5Dclose);
      std::vector<hsize_t> dims = dims_of(dataset.get());
      dims[0] = hsize_t{1} << 40;
      ASSERT_GE(H5Dset_extent(dataset.get(), dims.data()), 0) << name;
    }
  }
  const std::string counted = error_of([&] { shoal::count_frames(path); });
  EXPECT_NE(counted.find("claims 1099511627776"), std::string::npos) << counted;
  EXPECT_NE(counted.find("bytes can hold"), std::string::npos) << counted;
  EXPECT_NE(error_of([&] { shoal::read_last_frame(path); }).find("claims"), std::string::npos);
  EXPECT_NE(error_of([&] { shoal::TrajectoryReader reader(path); }).find("claims"),
            std::string::npos);
}

// ---- truncation --------------------------------------------------------------------------------

TEST(TrajectoryTruncate, CutsEveryDatasetAndAppendsAfterTheCut) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  const std::size_t n = 9;
  const Written w = make_trajectory(path, n, 5);
  shoal::truncate_frames(path, 3);
  EXPECT_EQ(shoal::count_frames(path), 3);
  for (const std::string& name : frame_datasets) {
    std::vector<hsize_t> dims;
    read_doubles(path, "/frames/" + name, &dims);
    EXPECT_EQ(dims[0], 3u) << name;
  }
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), w.frames[2]));

  std::mt19937_64 rng(11);
  const HostState next = random_state(n, 30, rng);
  shoal::append_frame(path, next, 0.5);
  EXPECT_EQ(shoal::count_frames(path), 4);
  EXPECT_TRUE(same_state(shoal::read_last_frame(path), next));

  const std::string message = error_of([&] { shoal::truncate_frames(path, 5); });
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_EQ(shoal::count_frames(path), 4);
}

// ---- frames written whole (shoal import's file) -------------------------------------------------

TEST(TrajectoryFramesFile, FramesGivenWholeReadBackBitForBitWithTheirOwnTimes) {
  ScratchDir dir;
  const std::string path = dir.file("frames.h5");
  std::mt19937_64 rng(11);
  std::vector<HostState> frames;
  for (const std::int64_t step : {0, 7, 9}) frames.push_back(random_state(5, step, rng));
  frames[1].time = 0.35;  // given times, not step * dt
  frames[2].time = 1.0;
  const std::vector<double> polarization = {0.125, 0.5, 0.875};
  shoal::write_frames_file(path, frames, polarization,
                           {{"dt", 0.25},
                            {"source", std::string("a test")},
                            {"answer", std::int64_t{42}}});

  const shoal::TrajectoryReader reader(path);
  EXPECT_FALSE(reader.info().run_record);
  EXPECT_EQ(reader.info().N, 5);
  ASSERT_EQ(reader.frame_count(), 3);
  for (std::int64_t k = 0; k < 3; ++k)
    EXPECT_TRUE(same_state(reader.frame(k), frames[std::size_t(k)])) << "frame " << k;
  EXPECT_EQ(reader.times(), (std::vector<double>{0.0, 0.35, 1.0}));
  EXPECT_EQ(read_doubles(path, "/frames/polarization"), polarization);
  EXPECT_EQ(read_int64s(path, "/frames/step"), (std::vector<std::int64_t>{0, 7, 9}));
  EXPECT_EQ(read_attribute<std::int64_t>(path, "/", "N", H5T_NATIVE_INT64), 5);
  EXPECT_EQ(read_attribute<std::int64_t>(path, "/", "format_version", H5T_NATIVE_INT64), 1);
  EXPECT_EQ(read_attribute<std::int64_t>(path, "/", "answer", H5T_NATIVE_INT64), 42);
  EXPECT_EQ(read_attribute<double>(path, "/", "dt", H5T_NATIVE_DOUBLE), 0.25);
  EXPECT_EQ(string_attribute(path, "/", "format"), "shoal-trajectory");
  EXPECT_EQ(string_attribute(path, "/", "source"), "a test");
  // Stored whole: F x N, not extendible; no checkpoint, so nothing for --restart.
  std::vector<hsize_t> dims, max_dims;
  {
    const H5 file = open_file(path);
    const H5 x(H5Dopen2(file.get(), "/frames/x", H5P_DEFAULT), H5Dclose);
    dims = dims_of(x.get(), &max_dims);
  }
  EXPECT_EQ(dims, (std::vector<hsize_t>{3, 5}));
  EXPECT_EQ(max_dims, dims);
  EXPECT_EQ(shoal::not_a_run(path), "frames");
  EXPECT_NE(error_of([&] { shoal::read_checkpoint(path); }).find("no /checkpoint group"),
            std::string::npos);
}

TEST(TrajectoryFramesFile, RefusesFramesThatDoNotFitAndWritesNothing) {
  ScratchDir dir;
  const std::string path = dir.file("frames.h5");
  std::mt19937_64 rng(12);
  std::vector<HostState> frames = {random_state(5, 0, rng), random_state(4, 1, rng),
                                   random_state(5, 2, rng)};
  EXPECT_NE(error_of([&] { shoal::write_frames_file(path, frames, {0, 0, 0}, {}); })
                .find("frame 1 has 4 swimmers, frame 0 has 5"),
            std::string::npos);
  frames[1] = random_state(5, 1, rng);
  EXPECT_NE(error_of([&] { shoal::write_frames_file(path, frames, {0, 0}, {}); })
                .find("2 polarizations for 3 frames"),
            std::string::npos);
  EXPECT_NE(error_of([&] { shoal::write_frames_file(path, {}, {}, {}); })
                .find("there are no frames"),
            std::string::npos);
  EXPECT_NE(error_of([&] { shoal::write_frames_file(path, {HostState{}}, {0}, {}); })
                .find("the frames have no swimmers"),
            std::string::npos);
  EXPECT_FALSE(fs::exists(path));
}


}  // namespace
