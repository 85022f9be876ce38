// libFuzzer target: a valid trajectory whose objects the input rewrites through HDF5 itself, so
// that the file is well-formed HDF5 but not what shoal wrote: attributes and datasets deleted,
// of other types (integers, floats, fixed and variable strings) and shapes (scalar, 1-D, 2-D,
// empty), groups that are datasets and datasets that are groups, extents grown or cut, values
// out of range (negative, huge, NaN), dangling links. The readers must return or throw
// TrajectoryError, as for damaged bytes (trajectory_fuzzer.cpp).
#include <hdf5.h>

#include <array>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <fstream>
#include <iterator>
#include <limits>
#include <string>
#include <vector>

#include "fuzz_support.hpp"
#include "trajectory_readers.hpp"

namespace {

enum class Kind { attribute, dataset, group };
struct Target {
  const char* parent;  // the object that holds an attribute, or the link's group
  const char* name;
  Kind kind;
};

constexpr std::array<Target, 33> targets = {{
    {"/", "format", Kind::attribute},       {"/", "format_version", Kind::attribute},
    {"/", "N", Kind::attribute},            {"/", "I_a", Kind::attribute},
    {"/", "I_n", Kind::attribute},          {"/", "I_f", Kind::attribute},
    {"/", "gamma", Kind::attribute},        {"/", "dt", Kind::attribute},
    {"/", "seed", Kind::attribute},         {"/", "shoal_version", Kind::attribute},
    {"/", "save_every", Kind::attribute},   {"/", "checkpoint_every", Kind::attribute},
    {"/", "T", Kind::attribute},            {"/", "flow", Kind::attribute},
    {"/", "flow_tol", Kind::attribute},     {"/", "delaunay", Kind::attribute},
    {"/frames", "step", Kind::dataset},     {"/frames", "time", Kind::dataset},
    {"/frames", "polarization", Kind::dataset}, {"/frames", "x", Kind::dataset},
    {"/frames", "y", Kind::dataset},        {"/frames", "theta", Kind::dataset},
    {"/", "frames", Kind::group},           {"/", "checkpoint", Kind::group},
    {"/checkpoint", "slot0", Kind::group},  {"/checkpoint", "slot1", Kind::group},
    {"/checkpoint/slot1", "x", Kind::dataset}, {"/checkpoint/slot1", "y", Kind::dataset},
    {"/checkpoint/slot1", "theta", Kind::dataset},
    {"/checkpoint/slot1", "step", Kind::attribute}, {"/checkpoint/slot1", "time", Kind::attribute},
    {"/checkpoint/slot1", "frame_count", Kind::attribute},
    {"/checkpoint/slot1", "checksum", Kind::attribute},
}};

constexpr std::array<double, 12> values = {
    0.0, 1.0, -1.0, 3.0, 2.0, 0.01, 2147483648.0, 4.6116860184273879e18, 1e300, -1e300,
    std::numeric_limits<double>::quiet_NaN(), std::numeric_limits<double>::infinity()};
constexpr std::array<const char*, 7> texts = {"", "shoal-trajectory", "direct", "fmm", "repair",
                                              "rebuild", "x\xff\x01y"};

std::string full(const Target& t) {
  return std::string(t.parent) + (std::string(t.parent) == "/" ? "" : "/") + t.name;
}

hid_t type_of(std::uint8_t kind, std::uint8_t param) {
  switch (kind % 8) {
    case 0: return H5Tcopy(H5T_NATIVE_INT8);
    case 1: return H5Tcopy(H5T_NATIVE_INT32);
    case 2: return H5Tcopy(H5T_NATIVE_INT64);
    case 3: return H5Tcopy(H5T_NATIVE_UINT64);
    case 4: return H5Tcopy(H5T_NATIVE_FLOAT);
    case 5: return H5Tcopy(H5T_NATIVE_DOUBLE);
    case 6: {
      const hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, 1 + param % 20);
      return t;
    }
    default: {
      const hid_t t = H5Tcopy(H5T_C_S1);
      H5Tset_size(t, H5T_VARIABLE);
      return t;
    }
  }
}

/// A space of rank param % 3 (scalar, 1-D, 2-D), each extent 0 to 3.
hid_t space_of(std::uint8_t param, std::vector<hsize_t>& dims) {
  const int rank = param % 3;
  dims.assign(rank, 0);
  for (int r = 0; r < rank; ++r) dims[r] = (param >> (2 + 2 * r)) & 3;
  return rank == 0 ? H5Screate(H5S_SCALAR) : H5Screate_simple(rank, dims.data(), nullptr);
}

/// Writes the same value into every element of an attribute or dataset of type `type`.
template <class Write>
void fill(hid_t type, hsize_t count, std::uint8_t param, Write&& write) {
  if (H5Tget_class(type) == H5T_STRING) {
    const std::string text = texts[param % texts.size()];
    if (H5Tis_variable_str(type) > 0) {
      std::vector<const char*> all(count, text.c_str());
      write(type, all.data());
    } else {
      const std::size_t size = H5Tget_size(type);
      std::vector<char> all(count * size, '\0');
      for (hsize_t i = 0; i < count; ++i) text.copy(all.data() + i * size, size);
      write(type, all.data());
    }
    return;
  }
  std::vector<double> all(count, values[param % values.size()]);
  write(H5T_NATIVE_DOUBLE, all.data());
}

hsize_t points(hid_t space) {
  const hssize_t n = H5Sget_simple_extent_npoints(space);
  return n > 0 ? hsize_t(n) : 0;
}

void remove(hid_t file, const Target& t) {
  if (t.kind == Kind::attribute) {
    H5Adelete_by_name(file, t.parent, t.name, H5P_DEFAULT);
  } else {
    H5Ldelete(file, full(t).c_str(), H5P_DEFAULT);
  }
}

/// Replaces the target by an attribute (for an attribute), a dataset or a group (for a link).
void replace(hid_t file, const Target& t, std::uint8_t kind, std::uint8_t param) {
  remove(file, t);
  if (t.kind != Kind::attribute && kind >= 200) {
    const hid_t g = H5Gcreate2(file, full(t).c_str(), H5P_DEFAULT, H5P_DEFAULT, H5P_DEFAULT);
    if (g >= 0) H5Gclose(g);
    return;
  }
  std::vector<hsize_t> dims;
  const hid_t type = type_of(kind, param);
  const hid_t space = space_of(param >> 3, dims);
  const hsize_t count = points(space);
  if (t.kind == Kind::attribute) {
    const hid_t a = H5Acreate_by_name(file, t.parent, t.name, type, space, H5P_DEFAULT,
                                      H5P_DEFAULT, H5P_DEFAULT);
    if (a >= 0) {
      fill(type, count, param, [&](hid_t mem, const void* data) { H5Awrite(a, mem, data); });
      H5Aclose(a);
    }
  } else {
    const hid_t dcpl = H5Pcreate(H5P_DATASET_CREATE);
    if (!dims.empty() && (kind & 8) != 0) {  // chunked and extendible, as shoal writes /frames
      std::vector<hsize_t> chunk(dims.size(), 1), maxdims(dims.size(), H5S_UNLIMITED);
      H5Pset_chunk(dcpl, int(chunk.size()), chunk.data());
      H5Sset_extent_simple(space, int(dims.size()), dims.data(), maxdims.data());
    }
    const hid_t d = H5Dcreate2(file, full(t).c_str(), type, space, H5P_DEFAULT, dcpl, H5P_DEFAULT);
    if (d >= 0) {
      fill(type, count, param,
           [&](hid_t mem, const void* data) { H5Dwrite(d, mem, H5S_ALL, H5S_ALL, H5P_DEFAULT, data); });
      H5Dclose(d);
    }
    H5Pclose(dcpl);
  }
  H5Sclose(space);
  H5Tclose(type);
}

/// Rewrites one element (an attribute's every element) with a value, in the object's own type.
void overwrite(hid_t file, const Target& t, std::uint8_t index, std::uint8_t param) {
  if (t.kind == Kind::group) return;
  if (t.kind == Kind::attribute) {
    const hid_t a = H5Aopen_by_name(file, t.parent, t.name, H5P_DEFAULT, H5P_DEFAULT);
    if (a < 0) return;
    const hid_t type = H5Aget_type(a), space = H5Aget_space(a);
    fill(type, points(space), param, [&](hid_t mem, const void* data) { H5Awrite(a, mem, data); });
    H5Sclose(space);
    H5Tclose(type);
    H5Aclose(a);
    return;
  }
  const hid_t d = H5Dopen2(file, full(t).c_str(), H5P_DEFAULT);
  if (d < 0) return;
  const hid_t type = H5Dget_type(d), space = H5Dget_space(d);
  const hsize_t n = points(space);
  if (n > 0 && H5Sget_simple_extent_ndims(space) > 0) {
    const hsize_t element = index % n;
    const int rank = H5Sget_simple_extent_ndims(space);
    std::vector<hsize_t> dims(rank), at(rank);
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    hsize_t rest = element;
    for (int r = rank - 1; r >= 0; --r) {
      at[r] = rest % dims[r];
      rest /= dims[r];
    }
    H5Sselect_elements(space, H5S_SELECT_SET, 1, at.data());
    const hsize_t one = 1;
    const hid_t memory = H5Screate_simple(1, &one, nullptr);
    fill(type, 1, param, [&](hid_t mem, const void* data) {
      H5Dwrite(d, mem, memory, space, H5P_DEFAULT, data);
    });
    H5Sclose(memory);
  }
  H5Sclose(space);
  H5Tclose(type);
  H5Dclose(d);
}

/// Grows or cuts a dataset's extent (only chunked, extendible ones change).
void resize(hid_t file, const Target& t, std::uint8_t a, std::uint8_t b) {
  if (t.kind != Kind::dataset) return;
  const hid_t d = H5Dopen2(file, full(t).c_str(), H5P_DEFAULT);
  if (d < 0) return;
  const hid_t space = H5Dget_space(d);
  const int rank = H5Sget_simple_extent_ndims(space);
  if (rank > 0) {
    std::vector<hsize_t> dims(rank);
    H5Sget_simple_extent_dims(space, dims.data(), nullptr);
    dims[0] = a % 8 == 7 ? hsize_t{1} << 40 : a % 8;  // and far more frames than are stored
    if (rank > 1) dims[1] = b % 8 == 7 ? hsize_t{1} << 40 : b % 8;
    H5Dset_extent(d, dims.data());
  }
  H5Sclose(space);
  H5Dclose(d);
}

/// Replaces a link by a soft link to another target's path, or to nothing.
void relink(hid_t file, const Target& t, std::uint8_t other) {
  if (t.kind == Kind::attribute) return;
  remove(file, t);
  const Target& to = targets[other % targets.size()];
  const std::string where = other >= 250 ? std::string("/nowhere") : full(to);
  H5Lcreate_soft(where.c_str(), file, full(t).c_str(), H5P_DEFAULT, H5P_DEFAULT);
}

const std::vector<char>& valid_file() {
  static const std::vector<char> bytes = [] {
    const std::string& path = shoal::fuzz::scratch_path(".valid.h5");
    shoal::fuzz::write_valid_trajectory(path);
    std::ifstream in(path, std::ios::binary);
    return std::vector<char>(std::istreambuf_iterator<char>(in), {});
  }();
  return bytes;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  if (size > 4 * 16) return -1;  // at most 16 edits: the interesting files are a few edits away
  const std::vector<char>& valid = valid_file();
  const std::string& path = shoal::fuzz::scratch_path(".h5");
  shoal::fuzz::write_bytes(path, reinterpret_cast<const std::uint8_t*>(valid.data()), valid.size());
  H5Eset_auto2(H5E_DEFAULT, nullptr, nullptr);
  const hid_t file = H5Fopen(path.c_str(), H5F_ACC_RDWR, H5P_DEFAULT);
  if (file < 0) std::abort();
  for (std::size_t i = 0; i + 4 <= size; i += 4) {
    const Target& t = targets[data[i + 1] % targets.size()];
    switch (data[i] % 5) {
      case 0: remove(file, t); break;
      case 1: replace(file, t, data[i + 2], data[i + 3]); break;
      case 2: overwrite(file, t, data[i + 2], data[i + 3]); break;
      case 3: resize(file, t, data[i + 2], data[i + 3]); break;
      default: relink(file, t, data[i + 2]); break;
    }
  }
  if (H5Fclose(file) < 0) std::abort();
  // SHOAL_FUZZ_WRITE=FILE.h5 keeps the edited file (tests/fuzz_regressions.cmake runs shoal on it).
  if (const char* keep = std::getenv("SHOAL_FUZZ_WRITE")) {
    std::ifstream in(path, std::ios::binary);
    const std::vector<char> bytes(std::istreambuf_iterator<char>(in), {});
    shoal::fuzz::write_bytes(keep, reinterpret_cast<const std::uint8_t*>(bytes.data()), bytes.size());
  }
  shoal::fuzz::read_every_way(path);
  return 0;
}
