// The HDF5 trajectory: the layout users' scripts rely on, exact round trips, checkpoints, errors,
// and kill -9 at random moments while a writer appends.
#include "shoal/io/trajectory.hpp"
#include "shoal/run/init_seed.hpp"

#include "shoal/io/output_file.hpp"
#include "shoal/core/usage_error.hpp"

#include <gtest/gtest.h>
#include <hdf5.h>
#include <fcntl.h>
#include <signal.h>
#include <sys/file.h>
#include <sys/wait.h>
#include <unistd.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <functional>
#include <iostream>
#include <iterator>
#include <limits>
#include <random>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace {

namespace fs = std::filesystem;
using shoal::Checkpoint;
using shoal::HostState;
using shoal::RunInfo;
using shoal::TrajectoryError;

// ---- scaffolding ----------------------------------------------------------------------------------

/// A fresh directory, removed with everything in it at the end of the test.
class ScratchDir {
 public:
  ScratchDir() {
    std::string name = (fs::temp_directory_path() / "shoal-trajectory-XXXXXX").string();
    if (::mkdtemp(name.data()) == nullptr) throw std::runtime_error("mkdtemp failed");
    path_ = name;
  }
  ~ScratchDir() {
    std::error_code ignored;
    fs::remove_all(path_, ignored);
  }
  std::string file(const std::string& name) const { return (path_ / name).string(); }
  std::vector<std::string> entries() const {
    std::vector<std::string> names;
    for (const auto& entry : fs::directory_iterator(path_))
      names.push_back(entry.path().filename().string());
    return names;
  }

 private:
  fs::path path_;
};

/// One HDF5 identifier, closed at the end of its scope: the tests read files with the plain API.
class H5 {
 public:
  H5(hid_t id, herr_t (*closer)(hid_t)) : id_(id), closer_(closer) {}
  H5(const H5&) = delete;
  H5& operator=(const H5&) = delete;
  ~H5() {
    if (id_ >= 0) closer_(id_);
  }
  hid_t get() const { return id_; }
  bool ok() const { return id_ >= 0; }

 private:
  hid_t id_;
  herr_t (*closer_)(hid_t);
};

H5 open_file(const std::string& path, unsigned flags = H5F_ACC_RDONLY) {
  return H5(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose);
}

H5 new_file(const std::string& path) {
  return H5(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
}

std::vector<hsize_t> dims_of(hid_t dataset, std::vector<hsize_t>* max_dims = nullptr) {
  const H5 space(H5Dget_space(dataset), H5Sclose);
  std::vector<hsize_t> dims(static_cast<std::size_t>(H5Sget_simple_extent_ndims(space.get())));
  std::vector<hsize_t> max(dims.size());
  H5Sget_simple_extent_dims(space.get(), dims.data(), max.data());
  if (max_dims != nullptr) *max_dims = max;
  return dims;
}

/// A whole dataset, read into T (mem_type); its dims through `dims`.
template <class T>
std::vector<T> read_dataset(const std::string& path, const std::string& name, hid_t mem_type,
                            std::vector<hsize_t>* dims = nullptr) {
  const H5 file = open_file(path);
  const H5 dataset(H5Dopen2(file.get(), name.c_str(), H5P_DEFAULT), H5Dclose);
  if (!dataset.ok()) throw std::runtime_error("test reader: no " + name + " in " + path);
  const std::vector<hsize_t> shape = dims_of(dataset.get());
  hsize_t elements = 1;
  for (const hsize_t d : shape) elements *= d;
  std::vector<T> values(elements);
  if (elements > 0 &&
      H5Dread(dataset.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, values.data()) < 0)
    throw std::runtime_error("test reader: cannot read " + name + " in " + path);
  if (dims != nullptr) *dims = shape;
  return values;
}

std::vector<double> read_doubles(const std::string& path, const std::string& name,
                                 std::vector<hsize_t>* dims = nullptr) {
  return read_dataset<double>(path, name, H5T_NATIVE_DOUBLE, dims);
}

std::vector<std::int64_t> read_int64s(const std::string& path, const std::string& name) {
  return read_dataset<std::int64_t>(path, name, H5T_NATIVE_INT64);
}

template <class T>
T read_attribute(const std::string& path, const std::string& object, const char* name,
                 hid_t mem_type) {
  const H5 file = open_file(path);
  const H5 attribute(H5Aopen_by_name(file.get(), object.c_str(), name, H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
  T value{};
  if (H5Aread(attribute.get(), mem_type, &value) < 0)
    throw std::runtime_error(std::string("test reader: cannot read attribute ") + name);
  return value;
}

/// Overwrites (or creates) a scalar attribute with the HDF5 API, as a user's script might.
template <class T>
void set_attribute(const std::string& path, const char* name, hid_t type, const T& value) {
  const H5 file = open_file(path, H5F_ACC_RDWR);
  if (H5Aexists(file.get(), name) > 0) H5Adelete(file.get(), name);
  const H5 space(H5Screate(H5S_SCALAR), H5Sclose);
  const H5 attribute(H5Acreate2(file.get(), name, type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                     H5Aclose);
  ASSERT_GE(H5Awrite(attribute.get(), type, &value), 0);
}

/// Writes a 2-D (rows x n) double dataset, contiguous, with the plain API.
void write_matrix(hid_t file, const std::string& name, hsize_t rows, hsize_t n,
                  const std::vector<double>& values) {
  const hsize_t dims[2] = {rows, n};
  const H5 space(H5Screate_simple(2, dims, nullptr), H5Sclose);
  const H5 dataset(H5Dcreate2(file, name.c_str(), H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                              H5P_DEFAULT, H5P_DEFAULT),
                   H5Dclose);
  ASSERT_TRUE(dataset.ok()) << name;
  if (!values.empty()) {
    ASSERT_GE(H5Dwrite(dataset.get(), H5T_NATIVE_DOUBLE, H5S_ALL, H5S_ALL, H5P_DEFAULT,
                       values.data()),
              0);
  }
}

std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Bit-for-bit equality (NaN payloads and -0.0 included).
bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

bool same_state(const HostState& a, const HostState& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.theta, b.theta) &&
         a.step == b.step && std::memcmp(&a.time, &b.time, sizeof a.time) == 0;
}

/// The message of the TrajectoryError that `action` throws (any other exception fails the test).
std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const TrajectoryError& error) {
    return error.what();
  }
  return "<no TrajectoryError was thrown>";
}

RunInfo run_info(std::int64_t n) {
  RunInfo info;
  info.N = n;
  info.params.I_a = 9.25;
  info.params.I_n = 0.5;
  info.params.I_f = 0.01;
  info.params.gamma = 0.75;
  info.params.dt = 0.005;
  info.seed = 0xFEDCBA9876543210ull;  // above INT64_MAX: must survive as unsigned
  info.shoal_version = "0.1.0-test";
  info.save_every = 5;
  info.checkpoint_every = 20;
  info.T = 12.5;
  return info;
}

/// Random coordinates, with values that a lossy path would change: -0.0, a subnormal, inf, NaN.
HostState random_state(std::size_t n, std::int64_t step, std::mt19937_64& rng) {
  std::uniform_real_distribution<double> uniform(-1e3, 1e3);
  HostState s;
  for (std::vector<double>* v : {&s.x, &s.y, &s.theta}) {
    v->resize(n);
    for (double& value : *v) value = uniform(rng);
  }
  if (n >= 4) {
    s.x[0] = -0.0;
    s.x[1] = 4.9e-324;
    s.y[2] = std::numeric_limits<double>::infinity();
    s.theta[3] = std::numeric_limits<double>::quiet_NaN();
  }
  s.step = step;
  s.time = static_cast<double>(step) * 0.005;
  return s;
}

/// The frames as a run would write them: (F x N) row-major coordinates and the series.
struct Written {
  std::vector<HostState> frames;
  std::vector<double> polarization;

  std::vector<double> matrix(std::vector<double> HostState::*member) const {
    std::vector<double> m;
    for (const HostState& f : frames) m.insert(m.end(), (f.*member).begin(), (f.*member).end());
    return m;
  }
};

Written make_trajectory(const std::string& path, std::size_t n, int frame_count,
                        std::uint64_t seed = 7) {
  std::mt19937_64 rng(seed);
  Written w;
  for (int k = 0; k < frame_count; ++k) {
    w.frames.push_back(random_state(n, 10 * k, rng));
    w.polarization.push_back(std::uniform_real_distribution<double>(0, 1)(rng));
    if (k == 0)
      shoal::create_trajectory(path, run_info(static_cast<std::int64_t>(n)), w.frames[0],
                               w.polarization[0], false);
    else
      shoal::append_frame(path, w.frames[k], w.polarization[k]);
  }
  return w;
}

const std::vector<std::string> frame_datasets = {"step", "time", "polarization", "x", "y", "theta"};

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
std::string string_attribute(const std::string& path, const std::string& object, const char* name) {
  const H5 file = open_file(path);
  const H5 target(H5Oopen(file.get(), object.c_str(), H5P_DEFAULT), H5Oclose);
  if (!target.ok() || H5Aexists(target.get(), name) <= 0) return "(missing)";
  const H5 attribute(H5Aopen(target.get(), name, H5P_DEFAULT), H5Aclose);
  const H5 type(H5Aget_type(attribute.get()), H5Tclose);
  if (H5Tget_class(type.get()) != H5T_STRING || H5Tis_variable_str(type.get()) <= 0 ||
      H5Tget_cset(type.get()) != H5T_CSET_UTF8)
    return "(not a variable-length UTF-8 string)";
  const H5 memory(H5Tcopy(type.get()), H5Tclose);
  char* text = nullptr;
  if (H5Aread(attribute.get(), memory.get(), &text) < 0) return "(unreadable)";
  std::string value = text;
  H5free_memory(text);
  return value;
}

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

// ---- errors ------------------------------------------------------------------------------------

void expect_error(const std::function<void()>& action, const std::string& path,
                  const std::string& problem) {
  const std::string message = error_of(action);
  EXPECT_NE(message.find(path), std::string::npos) << message;
  EXPECT_NE(message.find(problem), std::string::npos) << message;
}

TEST(TrajectoryErrors, MissingFile) {
  ScratchDir dir;
  const std::string path = dir.file("absent.h5");
  expect_error([&] { shoal::read_run_info(path); }, path, "no such file");
  expect_error([&] { shoal::count_frames(path); }, path, "no such file");
  expect_error([&] { shoal::read_last_frame(path); }, path, "no such file");
  expect_error([&] { shoal::read_checkpoint(path); }, path, "no such file");
  std::mt19937_64 rng(1);
  expect_error([&] { shoal::append_frame(path, random_state(3, 1, rng), 0.0); }, path,
               "no such file");
  EXPECT_TRUE(dir.entries().empty());
}

TEST(TrajectoryErrors, NotAnHdf5File) {
  ScratchDir dir;
  const std::string path = dir.file("notes.h5");
  std::ofstream(path) << "step,x,y\n0,1,2\n";
  expect_error([&] { shoal::read_run_info(path); }, path, "not an HDF5 file");
  expect_error([&] { shoal::read_last_frame(path); }, path, "not an HDF5 file");
  expect_error([&] { shoal::count_frames(path); }, path, "not an HDF5 file");
}

TEST(TrajectoryErrors, Hdf5FileThatIsNotATrajectory) {
  ScratchDir dir;
  const std::string path = dir.file("other.h5");
  { const H5 file = new_file(path); }
  expect_error([&] { shoal::read_run_info(path); }, path, "not a shoal trajectory");
  expect_error([&] { shoal::count_frames(path); }, path, "no dataset /frames/step");
  expect_error([&] { shoal::read_last_frame(path); }, path, "no dataset /frames/x");
  expect_error([&] { shoal::read_checkpoint(path); }, path, "no /checkpoint");
}

TEST(TrajectoryErrors, WrongFormatOrVersion) {
  ScratchDir dir;
  const std::string path = dir.file("run.h5");
  make_trajectory(path, 4, 1);
  set_attribute(path, "format_version", H5T_NATIVE_INT64, std::int64_t{2});
  expect_error([&] { shoal::read_run_info(path); }, path, "format_version 2");

  set_attribute(path, "format_version", H5T_NATIVE_INT64, std::int64_t{1});
  EXPECT_EQ(shoal::read_run_info(path).N, 4);

  // A fixed-length string, as h5py writes from numpy bytes.
  const H5 type(H5Tcopy(H5T_C_S1), H5Tclose);
  H5Tset_size(type.get(), 8);
  const char other[8] = {'o', 't', 'h', 'e', 'r', 0, 0, 0};
  set_attribute(path, "format", type.get(), other);
  expect_error([&] { shoal::read_run_info(path); }, path, "format is 'other'");
}

TEST(TrajectoryErrors, MalformedFrames) {
  ScratchDir dir;
  const std::string path = dir.file("bad.h5");
  {
    const H5 file = new_file(path);
    const H5 group(H5Gcreate2(file.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    write_matrix(file.get(), "/frames/x", 2, 3, std::vector<double>(6, 1.0));
    write_matrix(file.get(), "/frames/y", 2, 4, std::vector<double>(8, 1.0));
    write_matrix(file.get(), "/frames/theta", 2, 3, std::vector<double>(6, 1.0));
  }
  expect_error([&] { shoal::read_last_frame(path); }, path, "different N");

  {
    const H5 file = new_file(path);
    const H5 group(H5Gcreate2(file.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    for (const char* name : {"/frames/x", "/frames/y", "/frames/theta"})
      write_matrix(file.get(), name, 0, 3, {});
  }
  expect_error([&] { shoal::read_last_frame(path); }, path, "no frames");

  {
    const H5 file = new_file(path);
    const H5 group(H5Gcreate2(file.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    const hsize_t n = 3;
    const H5 space(H5Screate_simple(1, &n, nullptr), H5Sclose);
    for (const char* name : {"/frames/x", "/frames/y", "/frames/theta"})
      H5 dataset(H5Dcreate2(file.get(), name, H5T_IEEE_F64LE, space.get(), H5P_DEFAULT,
                            H5P_DEFAULT, H5P_DEFAULT),
                 H5Dclose);
  }
  expect_error([&] { shoal::read_last_frame(path); }, path, "rank 1");
}

// ---- read_last_frame on a file made by hand ----------------------------------------------------

TEST(TrajectoryReadLastFrame, HandMadeFileWithOnlyCoordinates) {
  ScratchDir dir;
  const std::string path = dir.file("init.h5");
  const std::vector<double> x = {0.5, -1.25, 3.0}, y = {2.0, 0.0, -0.0}, theta = {0.1, 0.2, -3.1};
  {
    const H5 file = new_file(path);
    const H5 group(H5Gcreate2(file.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    write_matrix(file.get(), "/frames/x", 1, 3, x);
    write_matrix(file.get(), "/frames/y", 1, 3, y);
    write_matrix(file.get(), "/frames/theta", 1, 3, theta);
  }
  const HostState s = shoal::read_last_frame(path);
  EXPECT_TRUE(same_bits(s.x, x));
  EXPECT_TRUE(same_bits(s.y, y));
  EXPECT_TRUE(same_bits(s.theta, theta));
  EXPECT_EQ(s.step, 0);
  EXPECT_EQ(s.time, 0.0);
}

TEST(TrajectoryReadLastFrame, ShortestDatasetBoundsTheFrames) {
  ScratchDir dir;
  const std::string path = dir.file("init.h5");
  {
    const H5 file = new_file(path);
    const H5 group(H5Gcreate2(file.get(), "frames", H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT),
                   H5Gclose);
    write_matrix(file.get(), "/frames/x", 3, 2, {1, 2, 3, 4, 5, 6});
    write_matrix(file.get(), "/frames/y", 3, 2, {7, 8, 9, 10, 11, 12});
    write_matrix(file.get(), "/frames/theta", 2, 2, {0.1, 0.2, 0.3, 0.4});
  }
  const HostState s = shoal::read_last_frame(path);
  EXPECT_EQ(s.x, (std::vector<double>{3, 4}));
  EXPECT_EQ(s.y, (std::vector<double>{9, 10}));
  EXPECT_EQ(s.theta, (std::vector<double>{0.3, 0.4}));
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
