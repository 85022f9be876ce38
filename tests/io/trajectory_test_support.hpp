#pragma once
// What the trajectory's tests share (tests/io/test_trajectory*.cpp, test_checkpoints.cpp): a
// scratch folder, HDF5 handles and reads, random states and a small written run.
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

namespace shoal::trajectory_test {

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

inline H5 open_file(const std::string& path, unsigned flags = H5F_ACC_RDONLY) {
  return H5(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose);
}

inline H5 new_file(const std::string& path) {
  return H5(H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT), H5Fclose);
}

inline std::vector<hsize_t> dims_of(hid_t dataset, std::vector<hsize_t>* max_dims = nullptr) {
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

inline std::vector<double> read_doubles(const std::string& path, const std::string& name,
                                 std::vector<hsize_t>* dims = nullptr) {
  return read_dataset<double>(path, name, H5T_NATIVE_DOUBLE, dims);
}

inline std::vector<std::int64_t> read_int64s(const std::string& path, const std::string& name) {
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
inline void write_matrix(hid_t file, const std::string& name, hsize_t rows, hsize_t n,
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

inline std::string file_bytes(const std::string& path) {
  std::ifstream in(path, std::ios::binary);
  return std::string(std::istreambuf_iterator<char>(in), std::istreambuf_iterator<char>());
}

/// Bit-for-bit equality (NaN payloads and -0.0 included).
inline bool same_bits(const std::vector<double>& a, const std::vector<double>& b) {
  return a.size() == b.size() && std::memcmp(a.data(), b.data(), a.size() * sizeof(double)) == 0;
}

inline bool same_state(const HostState& a, const HostState& b) {
  return same_bits(a.x, b.x) && same_bits(a.y, b.y) && same_bits(a.theta, b.theta) &&
         a.step == b.step && std::memcmp(&a.time, &b.time, sizeof a.time) == 0;
}

/// The message of the TrajectoryError that `action` throws (any other exception fails the test).
inline std::string error_of(const std::function<void()>& action) {
  try {
    action();
  } catch (const TrajectoryError& error) {
    return error.what();
  }
  return "<no TrajectoryError was thrown>";
}

inline RunInfo run_info(std::int64_t n) {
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
inline HostState random_state(std::size_t n, std::int64_t step, std::mt19937_64& rng) {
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

inline Written make_trajectory(const std::string& path, std::size_t n, int frame_count,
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

inline const std::vector<std::string> frame_datasets = {"step", "time", "polarization", "x", "y", "theta"};


inline std::string string_attribute(const std::string& path, const std::string& object, const char* name) {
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


}  // namespace shoal::trajectory_test
