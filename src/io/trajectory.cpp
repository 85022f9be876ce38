// The HDF5 trajectory (layout in trajectory.hpp), written with the HDF5 C API.
//
// Kill safety (RELIABILITY.md, "A killed writer corrupts its HDF5 file"), the design:
//  - the default file format (no libver latest, no SWMR): no consistency flags that a kill would
//    leave set, so a plain reader opens the file after a kill;
//  - the file is open for writing only within one call (open, work, flush, close);
//  - a new file is written under a temporary name, fsynced and renamed into place;
//  - while open for writing, the file goes through the ordered driver below, which puts HDF5's
//    metadata on disk in an order such that a kill at any moment leaves a readable file;
//  - /frames: an append extends every dataset, then writes the frame. A kill may leave the last
//    frame incomplete (some extents longer, or an extent whose chunk is not in the index);
//    count_frames does not count it, and the next append or truncate_frames cuts it off.
//    truncate_frames cuts x, y and theta first, flushed, then the 1-D datasets;
//  - /checkpoint: two slots, written in place (their storage is allocated at creation), each
//    sealed by a checksum written after its data is on disk: a kill leaves the other slot valid.
//    create_trajectory writes frame 0 as the first checkpoint (slot0, frame_count 1).
// This holds against a killed process on a local POSIX file system; it does not make the data
// durable against a power cut (nothing but create_trajectory fsyncs).
#include "shoal/io/trajectory.hpp"

#include "shoal/io/atomic_file.hpp"
#include "shoal/io/hdf5_support.hpp"
#include "ordered_file_driver.hpp"

#include <hdf5.h>

#include <algorithm>
#include <array>
#include <cerrno>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <fcntl.h>
#include <iterator>
#include <limits>
#include <map>
#include <sys/file.h>
#include <sys/stat.h>
#include <unistd.h>
#include <utility>
#include <vector>

namespace shoal {
namespace {

using detail::check;
using detail::checked;
using detail::fail;
using detail::Id;
using detail::Problem;
using detail::ordered_file_access;
using detail::start_ordered_writing;

// ---- errors -------------------------------------------------------------------------------------


/// Silences HDF5's printing of its error stack while a public call runs (its failures become
/// exceptions here), and restores whatever the program had set.
class QuietHdf5 {
 public:
  QuietHdf5() {
    H5Eget_auto2(H5E_DEFAULT, &func_, &data_);
    H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  }
  ~QuietHdf5() { H5Eset_auto2(H5E_DEFAULT, func_, data_); }
  QuietHdf5(const QuietHdf5&) = delete;
  QuietHdf5& operator=(const QuietHdf5&) = delete;

 private:
  H5E_auto2_t func_ = nullptr;
  void* data_ = nullptr;
};

/// Runs body, turning a Problem into a TrajectoryError that names the action and the file.
template <class Body>
auto guarded(const char* action, const std::string& path, Body&& body) {
  const QuietHdf5 quiet;
  try {
    return body();
  } catch (const Problem& problem) {
    throw TrajectoryError(std::string("cannot ") + action + " trajectory '" + path +
                          "': " + problem.what());
  }
}

// ---- the layout ---------------------------------------------------------------------------------

constexpr const char* frames_group = "/frames";
constexpr const char* checkpoint_group = "/checkpoint";
constexpr std::array<const char*, 2> slot_names = {"slot0", "slot1"};
constexpr std::array<const char*, 3> coordinate_names = {"x", "y", "theta"};  // F x N each
constexpr hsize_t series_chunk = 1024;          // frames per chunk of the 1-D datasets
constexpr hsize_t max_chunk_swimmers = 131072;  // 1 MiB of doubles

std::string frames_path(const char* name) { return std::string(frames_group) + "/" + name; }

/// The three coordinate arrays of a state, in the order of coordinate_names.
std::array<const std::vector<double>*, 3> coordinates(const HostState& s) {
  return {&s.x, &s.y, &s.theta};
}
std::array<std::vector<double>*, 3> coordinates(HostState& s) { return {&s.x, &s.y, &s.theta}; }

/// Swimmers per chunk of a 2-D dataset: all of them, or equal parts of at most max_chunk_swimmers.
hsize_t chunk_swimmers(hsize_t n) {
  const hsize_t parts = (n + max_chunk_swimmers - 1) / max_chunk_swimmers;
  return (n + parts - 1) / parts;
}

std::size_t checked_size(const HostState& s) {
  const std::size_t n = s.x.size();
  if (s.y.size() != n || s.theta.size() != n)
    fail("the state's x, y and theta have different lengths (" + std::to_string(n) + ", " +
         std::to_string(s.y.size()) + ", " + std::to_string(s.theta.size()) + ")");
  return n;
}

// ---- files --------------------------------------------------------------------------------------

Id open_file(const std::string& path, unsigned flags) {
  struct stat info {};
  if (::stat(path.c_str(), &info) != 0)
    fail(errno == ENOENT ? std::string("no such file") : std::string(std::strerror(errno)));
  if (!S_ISREG(info.st_mode)) fail("not a regular file");
  const htri_t is_hdf5 = H5Fis_hdf5(path.c_str());
  if (is_hdf5 == 0) fail("not an HDF5 file");
  if (is_hdf5 < 0) fail("cannot be read (permissions?)");
  if (flags != H5F_ACC_RDWR)
    return checked(H5Fopen(path.c_str(), flags, H5P_DEFAULT), H5Fclose,
                   "HDF5 cannot open it (damaged, or open for writing elsewhere)");
  Id file = checked(H5Fopen(path.c_str(), flags, ordered_file_access().get()), H5Fclose,
                    "HDF5 cannot open it for writing (damaged, read-only, or open elsewhere)");
  start_ordered_writing(file.get());
  return file;
}

/// Flushes a file open for writing: through the ordered driver, every write reaches the disk.
void flush(hid_t file) { check(H5Fflush(file, H5F_SCOPE_LOCAL), "flushing the file failed"); }

/// Flushes and closes a file that was written; every other handle into it must be closed already,
/// or the close (and its errors) would be deferred until they are.
void finish_writing(Id& file) {
  flush(file.get());
  if (!file.close()) fail("closing the file failed");
}

/// True if every component of the absolute path `name` exists (H5Lexists fails on a missing
/// intermediate group rather than answering false).
bool has_object(hid_t file, const std::string& name) {
  if (name == "/") return true;
  for (std::size_t end = name.find('/', 1);; end = name.find('/', end + 1)) {
    const std::string prefix = name.substr(0, end);
    if (H5Lexists(file, prefix.c_str(), H5P_DEFAULT) <= 0) return false;
    if (end == std::string::npos) return true;
  }
}

Id open_group(hid_t file, const std::string& name) {
  if (!has_object(file, name)) fail("no group " + name);
  return checked(H5Gopen2(file, name.c_str(), H5P_DEFAULT), H5Gclose, "cannot open group " + name);
}

Id open_dataset(hid_t file, const std::string& name, hid_t dapl = H5P_DEFAULT) {
  if (!has_object(file, name)) fail("no dataset " + name);
  return checked(H5Dopen2(file, name.c_str(), dapl), H5Dclose, "cannot open dataset " + name);
}

/// No chunk cache for the /frames datasets: a frame is a whole chunk row, which HDF5 then moves
/// straight between the caller's vector and the file, with no copy in between.
Id uncached_access() {
  Id dapl = checked(H5Pcreate(H5P_DATASET_ACCESS), H5Pclose, "cannot create a property list");
  check(H5Pset_chunk_cache(dapl.get(), 0, 0, H5D_CHUNK_CACHE_W0_DEFAULT),
        "cannot set the chunk cache");
  return dapl;
}

std::vector<hsize_t> extent(hid_t dataset, const std::string& name) {
  const Id space = checked(H5Dget_space(dataset), H5Sclose, "cannot read the shape of " + name);
  const int rank = H5Sget_simple_extent_ndims(space.get());
  if (rank < 0) fail("cannot read the shape of " + name);
  std::vector<hsize_t> dims(static_cast<std::size_t>(rank));
  if (rank > 0) H5Sget_simple_extent_dims(space.get(), dims.data(), nullptr);
  return dims;
}

/// Fails if a dataset's shape claims more values than its file could hold (each stored value takes
/// at least a byte of it): a damaged header may claim any shape, and no read may then allocate, or
/// count frames, past what is there. Only for files open read-only, as every reader opens them: a
/// writer set the shapes itself, and its data may not be on disk yet.
void require_within_file(hid_t dataset, const std::string& name, const std::vector<hsize_t>& dims) {
  const Id file = checked(H5Iget_file_id(dataset), H5Fclose, "cannot inspect " + name);
  unsigned intent = 0;
  check(H5Fget_intent(file.get(), &intent), "cannot inspect " + name);
  if ((intent & H5F_ACC_RDWR) != 0) return;
  hsize_t bytes = 0;
  check(H5Fget_filesize(file.get(), &bytes), "cannot inspect " + name);
  hsize_t values = 1;
  bool within = true;
  for (const hsize_t d : dims) {
    within = within && (d == 0 || values <= bytes / d);
    values = within ? values * d : values;
  }
  if (!within || values > bytes) {
    std::string shape;
    for (const hsize_t d : dims) shape += (shape.empty() ? "" : " x ") + std::to_string(d);
    fail(name + " claims " + shape + " values, more than the file's " + std::to_string(bytes) +
         " bytes can hold");
  }
}

void require_numeric(hid_t dataset, const std::string& name) {
  const Id type = checked(H5Dget_type(dataset), H5Tclose, "cannot read the type of " + name);
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_FLOAT && type_class != H5T_INTEGER) fail(name + " is not numeric");
}

// ---- reading and writing parts of datasets ------------------------------------------------------

/// Moves `count` elements starting at `start` (one index per dimension) between the dataset and a
/// contiguous buffer of mem_type.
void transfer(bool write, hid_t dataset, const std::string& name, hid_t mem_type,
              std::vector<hsize_t> start, std::vector<hsize_t> count, void* buffer) {
  const Id file_space = checked(H5Dget_space(dataset), H5Sclose, "cannot select in " + name);
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start.data(), nullptr, count.data(),
                            nullptr),
        "cannot select in " + name);
  hsize_t elements = 1;
  for (const hsize_t c : count) elements *= c;
  const Id mem_space =
      checked(H5Screate_simple(1, &elements, nullptr), H5Sclose, "cannot make a dataspace");
  const herr_t status =
      write ? H5Dwrite(dataset, mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, buffer)
            : H5Dread(dataset, mem_type, mem_space.get(), file_space.get(), H5P_DEFAULT, buffer);
  check(status, (write ? "cannot write " : "cannot read ") + name);
}

template <class T>
void write_element(hid_t dataset, const std::string& name, hid_t mem_type, hsize_t index, T value) {
  transfer(true, dataset, name, mem_type, {index}, {1}, &value);
}

template <class T>
T read_element(hid_t dataset, const std::string& name, hid_t mem_type, hsize_t index) {
  T value{};
  transfer(false, dataset, name, mem_type, {index}, {1}, &value);
  return value;
}

void write_row(hid_t dataset, const std::string& name, hsize_t row, const std::vector<double>& v) {
  transfer(true, dataset, name, H5T_NATIVE_DOUBLE, {row, 0}, {1, v.size()},
           const_cast<double*>(v.data()));  // HDF5's write takes void* but only reads it
}

std::vector<double> read_row(hid_t dataset, const std::string& name, hsize_t row, hsize_t n) {
  std::vector<double> v(n);
  transfer(false, dataset, name, H5T_NATIVE_DOUBLE, {row, 0}, {1, n}, v.data());
  return v;
}

/// The HDF5 memory type of the values a whole dataset is read into or written from.
template <class T>
hid_t memory_type();
template <>
hid_t memory_type<double>() { return H5T_NATIVE_DOUBLE; }
template <>
hid_t memory_type<std::int64_t>() { return H5T_NATIVE_INT64; }

template <class T>
void write_all(hid_t dataset, const std::string& name, const std::vector<T>& v) {
  check(H5Dwrite(dataset, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
        "cannot write " + name);
}

template <class T>
std::vector<T> read_all_1d(hid_t dataset, const std::string& name) {
  const std::vector<hsize_t> dims = extent(dataset, name);
  if (dims.size() != 1) fail(name + " is not 1-D");
  require_within_file(dataset, name, dims);
  std::vector<T> v(dims[0]);
  check(H5Dread(dataset, memory_type<T>(), H5S_ALL, H5S_ALL, H5P_DEFAULT, v.data()),
        "cannot read " + name);
  return v;
}

// ---- attributes ---------------------------------------------------------------------------------

/// Writes a scalar attribute, creating it or overwriting it in place.
void write_attribute(hid_t object, const char* name, hid_t file_type, hid_t mem_type,
                     const void* value) {
  const std::string what = std::string("attribute ") + name;
  Id attribute;
  if (H5Aexists(object, name) > 0) {
    attribute = checked(H5Aopen(object, name, H5P_DEFAULT), H5Aclose, "cannot open " + what);
  } else {
    const Id space = checked(H5Screate(H5S_SCALAR), H5Sclose, "cannot make a dataspace");
    attribute = checked(H5Acreate2(object, name, file_type, space.get(), H5P_DEFAULT, H5P_DEFAULT),
                        H5Aclose, "cannot create " + what);
  }
  check(H5Awrite(attribute.get(), mem_type, value), "cannot write " + what);
}

void write_attribute(hid_t object, const char* name, std::int64_t value) {
  write_attribute(object, name, H5T_STD_I64LE, H5T_NATIVE_INT64, &value);
}
void write_attribute(hid_t object, const char* name, std::uint64_t value) {
  write_attribute(object, name, H5T_STD_U64LE, H5T_NATIVE_UINT64, &value);
}
void write_attribute(hid_t object, const char* name, double value) {
  write_attribute(object, name, H5T_IEEE_F64LE, H5T_NATIVE_DOUBLE, &value);
}

/// A variable-length UTF-8 string: what h5py reads back as a Python str.
Id string_type() {
  Id type = checked(H5Tcopy(H5T_C_S1), H5Tclose, "cannot make a string type");
  check(H5Tset_size(type.get(), H5T_VARIABLE), "cannot make a string type");
  check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot make a string type");
  return type;
}

void write_attribute(hid_t object, const char* name, const std::string& value) {
  const Id type = string_type();
  const char* text = value.c_str();
  write_attribute(object, name, type.get(), type.get(), &text);
}

/// The two string attributes every dataset carries: its units and a one-line description.
void describe(hid_t dataset, const char* units, const char* description) {
  write_attribute(dataset, "units", std::string(units));
  write_attribute(dataset, "description", std::string(description));
}

Id open_attribute(hid_t object, const char* name) {
  if (H5Aexists(object, name) <= 0) fail(std::string("no attribute '") + name + "'");
  Id attribute = checked(H5Aopen(object, name, H5P_DEFAULT), H5Aclose,
                         std::string("cannot open attribute '") + name + "'");
  const Id space = checked(H5Aget_space(attribute.get()), H5Sclose, "cannot read attribute");
  if (H5Sget_simple_extent_npoints(space.get()) != 1)
    fail(std::string("attribute '") + name + "' is not a single value");
  return attribute;
}

/// Reads a numeric scalar attribute, converting it to T (given as mem_type) as HDF5 does.
template <class T>
T read_attribute(hid_t object, const char* name, hid_t mem_type) {
  const Id attribute = open_attribute(object, name);
  const Id type = checked(H5Aget_type(attribute.get()), H5Tclose, "cannot read attribute type");
  const H5T_class_t type_class = H5Tget_class(type.get());
  if (type_class != H5T_INTEGER && type_class != H5T_FLOAT)
    fail(std::string("attribute '") + name + "' is not a number");
  T value{};
  check(H5Aread(attribute.get(), mem_type, &value),
        std::string("cannot read attribute '") + name + "'");
  return value;
}

std::int64_t read_int64(hid_t object, const char* name) {
  return read_attribute<std::int64_t>(object, name, H5T_NATIVE_INT64);
}
std::uint64_t read_uint64(hid_t object, const char* name) {
  return read_attribute<std::uint64_t>(object, name, H5T_NATIVE_UINT64);
}
double read_double(hid_t object, const char* name) {
  return read_attribute<double>(object, name, H5T_NATIVE_DOUBLE);
}

/// Reads a string attribute, variable-length (as written here) or fixed-length (as other tools
/// may write it).
std::string read_string(hid_t object, const char* name) {
  const Id attribute = open_attribute(object, name);
  const Id type = checked(H5Aget_type(attribute.get()), H5Tclose, "cannot read attribute type");
  const std::string problem = std::string("cannot read attribute '") + name + "'";
  if (H5Tget_class(type.get()) != H5T_STRING)
    fail(std::string("attribute '") + name + "' is not a string");
  if (H5Tis_variable_str(type.get()) > 0) {
    const Id mem_type = string_type();
    char* text = nullptr;
    check(H5Aread(attribute.get(), mem_type.get(), &text), problem);
    std::string value = text != nullptr ? text : "";
    H5free_memory(text);
    return value;
  }
  const std::size_t size = H5Tget_size(type.get());
  const Id mem_type = checked(H5Tcopy(H5T_C_S1), H5Tclose, problem);
  check(H5Tset_size(mem_type.get(), size), problem);
  std::string value(size, '\0');
  check(H5Aread(attribute.get(), mem_type.get(), value.data()), problem);
  value.resize(std::strlen(value.c_str()));  // null-terminated or null-padded
  while (!value.empty() && value.back() == ' ') value.pop_back();  // space-padded
  return value;
}

// ---- /frames ------------------------------------------------------------------------------------

/// The /frames datasets, in one order used everywhere: the 1-D series, then the F x N coordinates.
struct FrameDataset {
  const char* name;
  std::size_t rank;
  const char* units;  // "model length" = U / attraction rate, "model time" = 1 / attraction rate
  const char* description;
};
constexpr std::array<FrameDataset, 6> frame_datasets = {{
    {"step", 1, "1", "step number of each frame (time = step * dt)"},
    {"time", 1, "model time", "time of each frame"},
    {"polarization", 1, "1", "polarization P = |sum of headings| / N of each frame"},
    {"x", 2, "model length", "x position of each swimmer, frame x swimmer"},
    {"y", 2, "model length", "y position of each swimmer, frame x swimmer"},
    {"theta", 2, "rad", "heading angle of each swimmer in (-pi, pi], frame x swimmer"},
}};
constexpr std::size_t step_index = 0, time_index = 1, polarization_index = 2, x_index = 3;

/// Whether the chunks that hold `row` are in the dataset's chunk index. After a kill while frames
/// were cut (or appended by another writer) an extent on disk may cover a chunk that the index
/// does not hold: the row then reads as the fill value and is not a complete frame. A dataset
/// that is not chunked holds every row.
bool row_stored(hid_t dataset, const std::string& name, const std::vector<hsize_t>& dims,
                hsize_t row) {
  const Id dcpl = checked(H5Dget_create_plist(dataset), H5Pclose, "cannot inspect " + name);
  if (H5Pget_layout(dcpl.get()) != H5D_CHUNKED) return true;
  std::vector<hsize_t> chunk(dims.size());
  if (H5Pget_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()) < 0)
    fail("cannot read the chunks of " + name);
  std::vector<hsize_t> offset(dims.size(), 0);
  offset[0] = row - row % chunk[0];
  const hsize_t across = dims.size() == 2 ? dims[1] : 1;
  const hsize_t step = dims.size() == 2 ? chunk[1] : 1;
  for (hsize_t column = 0; column < across; column += step) {
    if (dims.size() == 2) offset[1] = column;
    unsigned filters = 0;
    haddr_t address = HADDR_UNDEF;
    hsize_t bytes = 0;
    check(H5Dget_chunk_info_by_coord(dataset, offset.data(), &filters, &address, &bytes),
          "cannot read the chunk index of " + name);
    if (address == HADDR_UNDEF) return false;
  }
  return true;
}

/// Which /frames datasets a reader needs.
enum class FramesUse {
  all,   // a shoal trajectory: all six
  init,  // a starting state: x, y, theta, and step and time if present (a hand-made file will do)
};

/// The /frames datasets, open, with their shapes and types checked, and the number of complete
/// frames: the least length over them, less a last frame that a kill left out of a chunk index.
struct Frames {
  std::array<Id, frame_datasets.size()> datasets;  // a dataset not used stays closed (get() < 0)
  hsize_t swimmers = 0;                            // N
  hsize_t count = 0;

  hid_t operator[](std::size_t i) const { return datasets[i].get(); }
};

Frames open_frames(hid_t file, FramesUse use = FramesUse::all) {
  Frames frames;
  frames.count = std::numeric_limits<hsize_t>::max();
  std::array<std::vector<hsize_t>, frame_datasets.size()> dims;
  const Id dapl = uncached_access();
  for (std::size_t i = 0; i < frame_datasets.size(); ++i) {
    const std::size_t rank = frame_datasets[i].rank;
    const std::string path = frames_path(frame_datasets[i].name);
    if (use == FramesUse::init && rank == 1 &&
        (i == polarization_index || !has_object(file, path)))
      continue;
    frames.datasets[i] = open_dataset(file, path, dapl.get());
    require_numeric(frames[i], path);
    dims[i] = extent(frames[i], path);
    if (dims[i].size() != rank)
      fail(path + " has rank " + std::to_string(dims[i].size()) + ", not " + std::to_string(rank));
    require_within_file(frames[i], path, dims[i]);
    if (rank == 2) {
      if (i == x_index) frames.swimmers = dims[i][1];
      if (dims[i][1] != frames.swimmers)
        fail("/frames/x, /frames/y and /frames/theta have different N");
    }
    frames.count = std::min(frames.count, dims[i][0]);
  }
  // Rows leave the index from the end (an append adds the last; a truncation removes the last
  // ones), so the rows that are not stored are a suffix.
  const auto last_row_stored = [&] {
    for (std::size_t i = 0; i < frame_datasets.size(); ++i)
      if (frames[i] >= 0 &&
          !row_stored(frames[i], frames_path(frame_datasets[i].name), dims[i], frames.count - 1))
        return false;
    return true;
  };
  while (frames.count > 0 && !last_row_stored()) --frames.count;
  return frames;
}

/// Sets the length of the /frames datasets [first, last) (by default all: an append extends them
/// all before it writes any).
void resize_frames(const Frames& frames, hsize_t count, std::size_t first = 0,
                   std::size_t last = frame_datasets.size()) {
  for (std::size_t i = first; i < last; ++i) {
    const std::string path = frames_path(frame_datasets[i].name);
    std::vector<hsize_t> dims = extent(frames[i], path);
    dims[0] = count;
    check(H5Dset_extent(frames[i], dims.data()), "cannot resize " + path);
  }
}

void write_frame(const Frames& frames, hsize_t index, const HostState& state,
                 double polarization) {
  write_element(frames[step_index], frames_path("step"), H5T_NATIVE_INT64, index, state.step);
  write_element(frames[time_index], frames_path("time"), H5T_NATIVE_DOUBLE, index, state.time);
  const auto values = coordinates(state);
  for (std::size_t c = 0; c < values.size(); ++c)
    write_row(frames[x_index + c], frames_path(coordinate_names[c]), index, *values[c]);
  write_element(frames[polarization_index], frames_path("polarization"), H5T_NATIVE_DOUBLE, index,
                polarization);
}

void require_swimmers(const Frames& frames, std::size_t n) {
  if (n != frames.swimmers)
    fail("the state has " + std::to_string(n) + " swimmers but the file has N = " +
         std::to_string(frames.swimmers));
}

// ---- /checkpoint --------------------------------------------------------------------------------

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

Id create_slot_dataset(hid_t file, const std::string& name, hsize_t n,
                       hid_t type = H5T_IEEE_F64LE);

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

// ---- creation -----------------------------------------------------------------------------------

/// Creation properties shared by every object: no timestamps, so that the same run writes the
/// same bytes and an append touches no more metadata than it must.
Id object_properties(hid_t list_class) {
  Id plist = checked(H5Pcreate(list_class), H5Pclose, "cannot create a property list");
  check(H5Pset_obj_track_times(plist.get(), false), "cannot set object properties");
  return plist;
}

Id create_group(hid_t file, const std::string& name) {
  const Id gcpl = object_properties(H5P_GROUP_CREATE);
  return checked(H5Gcreate2(file, name.c_str(), H5P_DEFAULT, gcpl.get(), H5P_DEFAULT), H5Gclose,
                 "cannot create group " + name);
}

/// A dataset of one frame, extendible along F, chunked; unwritten values read as the fill value
/// (NaN, or -1 for steps) rather than as plausible zeros.
Id create_frame_dataset(hid_t file, const std::string& name, hid_t type, hid_t fill_type,
                        const void* fill, std::vector<hsize_t> dims, std::vector<hsize_t> chunk) {
  const Id dcpl = object_properties(H5P_DATASET_CREATE);
  check(H5Pset_chunk(dcpl.get(), static_cast<int>(chunk.size()), chunk.data()),
        "cannot set the chunks of " + name);
  check(H5Pset_fill_value(dcpl.get(), fill_type, fill), "cannot set the fill value of " + name);
  std::vector<hsize_t> max_dims = dims;
  max_dims[0] = H5S_UNLIMITED;
  const Id space = checked(H5Screate_simple(static_cast<int>(dims.size()), dims.data(),
                                            max_dims.data()),
                           H5Sclose, "cannot make a dataspace");
  return checked(H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT, dcpl.get(),
                            H5P_DEFAULT),
                 H5Dclose, "cannot create " + name);
}

/// A checkpoint dataset: fixed size, contiguous, its storage allocated now, so that a checkpoint
/// is written in place and allocates nothing.
Id create_slot_dataset(hid_t file, const std::string& name, hsize_t n, hid_t type) {
  const Id dcpl = object_properties(H5P_DATASET_CREATE);
  check(H5Pset_layout(dcpl.get(), H5D_CONTIGUOUS), "cannot set the layout of " + name);
  check(H5Pset_alloc_time(dcpl.get(), H5D_ALLOC_TIME_EARLY), "cannot set allocation of " + name);
  const Id space = checked(H5Screate_simple(1, &n, nullptr), H5Sclose, "cannot make a dataspace");
  return checked(H5Dcreate2(file, name.c_str(), type, space.get(), H5P_DEFAULT,
                            dcpl.get(), H5P_DEFAULT),
                 H5Dclose, "cannot create " + name);
}

void write_new_file(const std::string& path, const RunInfo& info, const HostState& initial,
                    double polarization, const std::vector<std::int64_t>& order) {
  const hsize_t n = static_cast<hsize_t>(info.N);
  Id file = checked(
      H5Fcreate(path.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, ordered_file_access().get()), H5Fclose,
      "HDF5 cannot create '" + path + "'");
  {
    const Id root = open_group(file.get(), "/");
    write_attribute(root.get(), "format", std::string(trajectory_format));
    write_attribute(root.get(), "format_version", trajectory_format_version);
    write_attribute(root.get(), "N", info.N);
    write_attribute(root.get(), "I_a", info.params.I_a);
    write_attribute(root.get(), "I_n", info.params.I_n);
    write_attribute(root.get(), "I_f", info.params.I_f);
    write_attribute(root.get(), "gamma", info.params.gamma);
    write_attribute(root.get(), "dt", info.params.dt);
    write_attribute(root.get(), "seed", info.seed);
    write_attribute(root.get(), "shoal_version", info.shoal_version);
    write_attribute(root.get(), "save_every", info.save_every);
    write_attribute(root.get(), "checkpoint_every", info.checkpoint_every);
    write_attribute(root.get(), "T", info.T);
    if (!info.flow.empty()) {
      write_attribute(root.get(), "flow", info.flow);
      write_attribute(root.get(), "flow_tol", info.flow_tol);
    }
    if (!info.delaunay.empty()) write_attribute(root.get(), "delaunay", info.delaunay);
    write_attribute(root.get(), "sort_every", info.sort_every);
    write_attribute(root.get(), "flow_switch_distance", info.params.flow_switch_distance);
    if (!info.initial_headings.empty())
      write_attribute(root.get(), "initial_headings", info.initial_headings);
    if (!info.seed_origin.empty()) write_attribute(root.get(), "seed_origin", info.seed_origin);
    if (!info.init.file.empty()) {
      write_attribute(root.get(), "init_file", info.init.file);
      if (!info.init.file_given.empty())
        write_attribute(root.get(), "init_file_given", info.init.file_given);
      write_attribute(root.get(), "init_frame", info.init.frame);
      write_attribute(root.get(), "init_step", info.init.step);
      write_attribute(root.get(), "init_time", info.init.time);
      if (info.init.has_seed) write_attribute(root.get(), "init_seed", info.init.seed);
    }

    create_group(file.get(), frames_group);
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const std::int64_t no_step = -1;
    for (std::size_t i = 0; i < frame_datasets.size(); ++i) {
      const auto [name, rank, units, description] = frame_datasets[i];
      const bool is_step = i == step_index;
      const Id dataset = create_frame_dataset(
          file.get(), frames_path(name), is_step ? H5T_STD_I64LE : H5T_IEEE_F64LE,
          is_step ? H5T_NATIVE_INT64 : H5T_NATIVE_DOUBLE,
          is_step ? static_cast<const void*>(&no_step) : &nan,
          rank == 1 ? std::vector<hsize_t>{1} : std::vector<hsize_t>{1, n},
          rank == 1 ? std::vector<hsize_t>{series_chunk}
                    : std::vector<hsize_t>{1, chunk_swimmers(n)});
      describe(dataset.get(), units, description);
    }
    write_frame(open_frames(file.get()), 0, initial, polarization);

    create_group(file.get(), checkpoint_group);
    for (std::size_t slot = 0; slot < slot_names.size(); ++slot) {
      const Id group = create_group(file.get(), slot_path(slot));
      for (std::size_t c = 0; c < coordinate_names.size(); ++c) {
        const Id dataset =
            create_slot_dataset(file.get(), slot_path(slot) + "/" + coordinate_names[c], n);
        const FrameDataset& like = frame_datasets[x_index + c];
        describe(dataset.get(), like.units,
                 c == 2 ? "heading angle of each swimmer at the checkpoint's step"
                        : "position of each swimmer at the checkpoint's step");
      }
      const Id order = create_slot_dataset(file.get(), slot_path(slot) + "/order", n,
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
    write_slot(file.get(), 0, Checkpoint{initial, 1, false, order});
  }
  finish_writing(file);
}

}  // namespace

// ---- the interface ------------------------------------------------------------------------------

void create_trajectory(const std::string& path, const RunInfo& info, const HostState& initial,
                       double polarization, bool overwrite,
                       const std::vector<std::int64_t>& order) {
  guarded("create", path, [&] {
    struct stat existing {};
    if (!overwrite && ::lstat(path.c_str(), &existing) == 0)
      fail("the file exists; pass --overwrite to replace it");
    if (info.N <= 0) fail("N must be positive, not " + std::to_string(info.N));
    if (checked_size(initial) != static_cast<std::size_t>(info.N))
      fail("N = " + std::to_string(info.N) + " but the initial state has " +
           std::to_string(initial.size()) + " swimmers");

    // Without overwrite the name is claimed: of two runs made at once one is refused.
    detail::write_atomically(path, [&](const std::string& temporary) {
      write_new_file(temporary, info, initial, polarization, order);
    }, overwrite ? detail::Existing::replace : detail::Existing::refuse);
  });
}

void append_frame(const std::string& path, const HostState& state, double polarization) {
  guarded("append to", path, [&] {
    Id file = open_file(path, H5F_ACC_RDWR);
    {
      const Frames frames = open_frames(file.get());
      require_swimmers(frames, checked_size(state));
      // The new frame goes after the complete ones; a dataset that is longer (a kill during an
      // earlier append) is cut back by the resize.
      resize_frames(frames, frames.count + 1);
      write_frame(frames, frames.count, state, polarization);
    }
    finish_writing(file);
  });
}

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

namespace {

/// The run writer's attributes: a file with all of them is a run's, which a restart can continue.
constexpr std::array<const char*, 10> run_record = {
    "I_a", "I_n", "I_f", "gamma", "dt", "seed", "shoal_version", "save_every", "checkpoint_every",
    "T"};

/// The switch's H and the initial headings, where recorded: a file from before them has H = 0
/// (off) and, started from the disc, random headings. After init_file (which says which start).
void read_model_options(hid_t root, RunInfo& info) {
  if (H5Aexists(root, "flow_switch_distance") > 0) {
    const double H = read_double(root, "flow_switch_distance");
    if (!(H >= 0 && std::isfinite(H))) {
      char text[32];
      std::snprintf(text, sizeof text, "%.17g", H);
      fail("flow_switch_distance " + std::string(text) + " is not a finite number >= 0");
    }
    info.params.flow_switch_distance = H;
  }
  if (H5Aexists(root, "initial_headings") > 0) {
    info.initial_headings = read_string(root, "initial_headings");
    if (info.initial_headings != "random" && info.initial_headings != "aligned")
      fail("initial_headings '" + info.initial_headings + "' is neither 'random' nor 'aligned'");
  } else if (info.init.file.empty()) {
    info.initial_headings = "random";
  }
}

/// Checks format and format_version and reads the root attributes of an open file. With
/// `layout_only` (the analyses) a file that lacks the run's record is read too: format and
/// format_version are checked where present, N and the attributes present are read, and
/// RunInfo::run_record says that the rest is unknown (NaN).
RunInfo read_info(hid_t file, bool layout_only = false) {
  const Id root = open_group(file, "/");
  const auto present = [&](const char* name) { return H5Aexists(root.get(), name) > 0; };
  const bool has_record =
      std::all_of(run_record.begin(), run_record.end(), [&](const char* a) { return present(a); });
  if (layout_only && !has_record) {
    if (!present("format") && !has_object(file, frames_path("x")))
      fail("not a shoal trajectory (no 'format' attribute and no /frames/x)");
    if (present("format") && read_string(root.get(), "format") != trajectory_format)
      fail("not a shoal trajectory (format is '" + read_string(root.get(), "format") + "')");
    if (present("format_version") &&
        read_int64(root.get(), "format_version") != trajectory_format_version)
      fail("format_version " + std::to_string(read_int64(root.get(), "format_version")) +
           " is not supported");
    const double nan = std::numeric_limits<double>::quiet_NaN();
    const auto number = [&](const char* name) {
      return present(name) ? read_double(root.get(), name) : nan;
    };
    RunInfo info;
    info.run_record = false;
    info.N = present("N") ? read_int64(root.get(), "N") : -1;  // -1: the frames' width
    info.params = {number("I_a"), number("I_n"), number("I_f"), number("gamma"), number("dt")};
    info.T = number("T");
    read_model_options(root.get(), info);
    if (!present("initial_headings")) info.initial_headings.clear();  // not a run's: unknown
    if (present("flow")) info.flow = read_string(root.get(), "flow");
    if (present("flow_tol")) info.flow_tol = read_double(root.get(), "flow_tol");
    return info;
  }
  if (H5Aexists(root.get(), "format") <= 0) fail("not a shoal trajectory (no 'format' attribute)");
  const std::string format = read_string(root.get(), "format");
  if (format != trajectory_format)
    fail("not a shoal trajectory (format is '" + format + "', not '" + trajectory_format + "')");
  const std::int64_t version = read_int64(root.get(), "format_version");
  if (version != trajectory_format_version)
    fail("format_version " + std::to_string(version) + " is not supported (this shoal reads " +
         std::to_string(trajectory_format_version) + ")");
  RunInfo info;
  info.N = read_int64(root.get(), "N");
  info.params.I_a = read_double(root.get(), "I_a");
  info.params.I_n = read_double(root.get(), "I_n");
  info.params.I_f = read_double(root.get(), "I_f");
  info.params.gamma = read_double(root.get(), "gamma");
  info.params.dt = read_double(root.get(), "dt");
  info.seed = read_uint64(root.get(), "seed");
  info.shoal_version = read_string(root.get(), "shoal_version");
  info.save_every = read_int64(root.get(), "save_every");
  info.checkpoint_every = read_int64(root.get(), "checkpoint_every");
  info.T = read_double(root.get(), "T");
  // Files written before shoal recorded its numerical methods have none of these.
  if (H5Aexists(root.get(), "flow") > 0) {
    info.flow = read_string(root.get(), "flow");
    info.flow_tol = read_double(root.get(), "flow_tol");
  }
  if (H5Aexists(root.get(), "delaunay") > 0) info.delaunay = read_string(root.get(), "delaunay");
  if (H5Aexists(root.get(), "sort_every") > 0) {
    info.sort_every = read_int64(root.get(), "sort_every");
    if (info.sort_every < 0) fail("sort_every " + std::to_string(info.sort_every) + " is negative");
  }
  if (H5Aexists(root.get(), "seed_origin") > 0)
    info.seed_origin = read_string(root.get(), "seed_origin");
  if (H5Aexists(root.get(), "init_file") > 0) {
    info.init.file = read_string(root.get(), "init_file");
    if (H5Aexists(root.get(), "init_file_given") > 0)
      info.init.file_given = read_string(root.get(), "init_file_given");
    info.init.frame = read_int64(root.get(), "init_frame");
    info.init.step = read_int64(root.get(), "init_step");
    info.init.time = read_double(root.get(), "init_time");
    info.init.has_seed = H5Aexists(root.get(), "init_seed") > 0;
    if (info.init.has_seed) info.init.seed = read_uint64(root.get(), "init_seed");
  }
  read_model_options(root.get(), info);
  return info;
}

}  // namespace

std::string not_a_run(const std::string& path) {
  try {
    return guarded("read", path, [&]() -> std::string {
      const Id file = open_file(path, H5F_ACC_RDONLY);
      const Id root = open_group(file.get(), "/");
      const auto present = [&](const char* name) { return H5Aexists(root.get(), name) > 0; };
      if (std::all_of(run_record.begin(), run_record.end(), present)) return "";
      if (present("source") && read_string(root.get(), "source") == "shoal import")
        return "imported";
      return has_object(file.get(), frames_path("x")) ? "frames" : "";
    });
  } catch (const TrajectoryError&) {
    return "";  // read_run_info says what is wrong with it
  }
}

RunInfo read_run_info(const std::string& path) {
  return guarded("read", path, [&] {
    const Id file = open_file(path, H5F_ACC_RDONLY);
    return read_info(file.get());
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

std::int64_t count_frames(const std::string& path) {
  return guarded("read", path, [&] {
    const Id file = open_file(path, H5F_ACC_RDONLY);
    return static_cast<std::int64_t>(open_frames(file.get()).count);
  });
}

void truncate_frames(const std::string& path, std::int64_t frame_count) {
  guarded("truncate", path, [&] {
    Id file = open_file(path, H5F_ACC_RDWR);
    {
      const Frames frames = open_frames(file.get());
      if (frame_count < 0 || static_cast<hsize_t>(frame_count) > frames.count)
        fail("cannot cut to " + std::to_string(frame_count) + " frames: it has " +
             std::to_string(frames.count) + " complete frames");
      // Cutting a 1-D dataset rewrites its last chunk at once (HDF5 fills the cut-off part), so
      // that data is gone before the new lengths reach the disk. Cut x, y and theta first (that
      // removes whole chunks) and flush: from then on the frames past the cut are not counted.
      const auto cut = static_cast<hsize_t>(frame_count);
      resize_frames(frames, cut, x_index);
      flush(file.get());
      resize_frames(frames, cut, 0, x_index);
    }
    finish_writing(file);
  });
}

void set_end_time(const std::string& path, double T) {
  guarded("update", path, [&] {
    Id file = open_file(path, H5F_ACC_RDWR);
    {
      const Id root = open_group(file.get(), "/");
      write_attribute(root.get(), "T", T);
    }
    finish_writing(file);
  });
}

HostState read_last_frame(const std::string& path) { return read_initial_frame(path).state; }

InitialFrame read_initial_frame(const std::string& path) {
  return guarded("read", path, [&] {
    const Id file = open_file(path, H5F_ACC_RDONLY);
    const Frames frames = open_frames(file.get(), FramesUse::init);
    if (frames.count == 0) fail("it has no frames");
    if (frames.swimmers == 0) fail("its frames have no swimmers");
    const hsize_t last = frames.count - 1;
    InitialFrame initial;
    initial.source.frame = static_cast<std::int64_t>(last);
    {
      const Id root = open_group(file.get(), "/");
      initial.source.has_seed = H5Aexists(root.get(), "seed") > 0;
      if (initial.source.has_seed) initial.source.seed = read_uint64(root.get(), "seed");
    }
    HostState& state = initial.state;
    const auto values = coordinates(state);
    for (std::size_t c = 0; c < values.size(); ++c)
      *values[c] = read_row(frames[x_index + c], frames_path(coordinate_names[c]), last,
                            frames.swimmers);
    if (frames[step_index] >= 0)
      state.step =
          read_element<std::int64_t>(frames[step_index], frames_path("step"), H5T_NATIVE_INT64, last);
    if (frames[time_index] >= 0)
      state.time =
          read_element<double>(frames[time_index], frames_path("time"), H5T_NATIVE_DOUBLE, last);
    initial.source.step = state.step;
    initial.source.time = state.time;
    return initial;
  });
}

std::vector<double> read_polarization(const std::string& path, std::int64_t frames) {
  return guarded("read", path, [&] {
    const Id file = open_file(path, H5F_ACC_RDONLY);
    const Frames f = open_frames(file.get());
    if (frames < 0 || static_cast<hsize_t>(frames) > f.count)
      fail("it has " + std::to_string(f.count) + " complete frames, not " +
           std::to_string(frames));
    std::vector<double> p = read_all_1d<double>(f[polarization_index], frames_path("polarization"));
    p.resize(static_cast<std::size_t>(frames));
    return p;
  });
}

std::uint64_t init_seed_for(std::uint64_t source_seed, std::int64_t source_step) {
  // SplitMix64's finaliser (Steele, Lea and Flood 2014), applied twice.
  const auto mix = [](std::uint64_t z) {
    z += 0x9e3779b97f4a7c15ull;
    z = (z ^ (z >> 30)) * 0xbf58476d1ce4e5b9ull;
    z = (z ^ (z >> 27)) * 0x94d049bb133111ebull;
    return z ^ (z >> 31);
  };
  return mix(source_seed ^ mix(static_cast<std::uint64_t>(source_step)));
}

struct TrajectoryReader::Impl {
  std::string path;
  Id file;
  RunInfo info;
  Frames frames;
  hsize_t stored = 0;
};

TrajectoryReader::TrajectoryReader(const std::string& path) : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  guarded("read", path, [&] {
    impl_->file = open_file(path, H5F_ACC_RDONLY);
    impl_->info = read_info(impl_->file.get(), /*layout_only=*/true);
    impl_->frames = open_frames(impl_->file.get(),
                                impl_->info.run_record ? FramesUse::all : FramesUse::init);
    impl_->stored = extent(impl_->frames[x_index], frames_path("x"))[0];
    if (impl_->info.N < 0) impl_->info.N = static_cast<std::int64_t>(impl_->frames.swimmers);
    if (impl_->frames[time_index] < 0 &&
        (impl_->frames[step_index] < 0 || !std::isfinite(impl_->info.params.dt)))
      fail("its frames have no times: it needs /frames/time, or /frames/step and the attribute dt");
    if (static_cast<std::int64_t>(impl_->frames.swimmers) != impl_->info.N)
      fail("its frames have " + std::to_string(impl_->frames.swimmers) +
           " swimmers but its attribute N is " + std::to_string(impl_->info.N));
  });
}

TrajectoryReader::~TrajectoryReader() = default;
TrajectoryReader::TrajectoryReader(TrajectoryReader&&) noexcept = default;
TrajectoryReader& TrajectoryReader::operator=(TrajectoryReader&&) noexcept = default;

const std::string& TrajectoryReader::path() const { return impl_->path; }
const RunInfo& TrajectoryReader::info() const { return impl_->info; }
std::int64_t TrajectoryReader::frame_count() const {
  return static_cast<std::int64_t>(impl_->frames.count);
}
std::int64_t TrajectoryReader::stored_frames() const {
  return static_cast<std::int64_t>(impl_->stored);
}

HostState TrajectoryReader::frame(std::int64_t index) const {
  return guarded("read", impl_->path, [&] {
    const Frames& frames = impl_->frames;
    if (index < 0 || static_cast<hsize_t>(index) >= frames.count)
      fail("no complete frame " + std::to_string(index) + " (it has " +
           std::to_string(frames.count) + ")");
    const auto row = static_cast<hsize_t>(index);
    HostState state;
    const auto values = coordinates(state);
    for (std::size_t c = 0; c < values.size(); ++c)
      *values[c] =
          read_row(frames[x_index + c], frames_path(coordinate_names[c]), row, frames.swimmers);
    // A file with only the layout may lack one of step and time (not both: see the constructor).
    state.step = frames[step_index] < 0 ? index
                                        : read_element<std::int64_t>(frames[step_index],
                                                                     frames_path("step"),
                                                                     H5T_NATIVE_INT64, row);
    state.time = frames[time_index] < 0 ? double(state.step) * impl_->info.params.dt
                                        : read_element<double>(frames[time_index],
                                                               frames_path("time"),
                                                               H5T_NATIVE_DOUBLE, row);
    return state;
  });
}

std::vector<double> TrajectoryReader::times() const {
  return guarded("read", impl_->path, [&] {
    const Frames& frames = impl_->frames;
    std::vector<double> t;
    if (frames[time_index] >= 0) {
      t = read_all_1d<double>(frames[time_index], frames_path("time"));
    } else {
      for (hsize_t row = 0; row < frames.count; ++row)
        t.push_back(double(read_element<std::int64_t>(frames[step_index], frames_path("step"),
                                                      H5T_NATIVE_INT64, row)) *
                    impl_->info.params.dt);
    }
    t.resize(frames.count);
    return t;
  });
}

}  // namespace shoal
