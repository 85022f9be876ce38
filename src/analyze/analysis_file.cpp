#include "analysis_file.hpp"

#include <fcntl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <cstdio>
#include <cstring>
#include <map>
#include <stdexcept>

#include "shoal/io/hdf5_support.hpp"

namespace shoal::analysis {

using detail::check;
using detail::checked;
using detail::Id;

namespace {

/// A link creation list that makes the groups on a dataset's path.
Id intermediate_groups() {
  Id list = checked(H5Pcreate(H5P_LINK_CREATE), H5Pclose, "cannot make a property list");
  check(H5Pset_create_intermediate_group(list.get(), 1), "cannot set intermediate groups");
  return list;
}

Id simple_space(std::initializer_list<hsize_t> dims) {
  const std::vector<hsize_t> d(dims);
  return checked(H5Screate_simple(int(d.size()), d.data(), nullptr), H5Sclose,
                 "cannot make a dataspace");
}

}  // namespace

struct AnalysisFile::Impl {
  std::string path, temporary;
  std::unique_ptr<detail::Claim> claim;  // removes the temporary unless published
  Id file;
  std::map<std::string, Id> matrices;  // the row-by-row datasets, open until commit
  bool committed = false;

  void create_dataset(const std::string& name, hid_t type, const Id& space, const void* data,
                      hid_t mem_type, const About& about) {
    const Id links = intermediate_groups();
    const Id set = checked(H5Dcreate2(file.get(), name.c_str(), type, space.get(), links.get(),
                                      H5P_DEFAULT, H5P_DEFAULT),
                           H5Dclose, "cannot create " + name);
    check(H5Dwrite(set.get(), mem_type, H5S_ALL, H5S_ALL, H5P_DEFAULT, data),
          "cannot write " + name);
    describe(set.get(), name, about);
  }

  /// A variable-length UTF-8 string attribute of an open object.
  void string_attribute(hid_t object, const std::string& object_name, const std::string& name,
                        const std::string& value) {
    const Id type = checked(H5Tcopy(H5T_C_S1), H5Tclose, "cannot make a string type");
    check(H5Tset_size(type.get(), H5T_VARIABLE), "cannot make a string type");
    check(H5Tset_cset(type.get(), H5T_CSET_UTF8), "cannot make a string type");
    const Id space = checked(H5Screate(H5S_SCALAR), H5Sclose, "cannot make a dataspace");
    const Id a = checked(H5Acreate2(object, name.c_str(), type.get(), space.get(), H5P_DEFAULT,
                                    H5P_DEFAULT),
                         H5Aclose, "cannot create attribute " + name + " of " + object_name);
    const char* text = value.c_str();
    check(H5Awrite(a.get(), type.get(), &text), "cannot write attribute " + name);
  }

  void describe(hid_t object, const std::string& name, const About& about) {
    string_attribute(object, name, "units", about.units);
    string_attribute(object, name, "description", about.description);
  }

  template <class T>
  void attribute(const std::string& object, const std::string& name, hid_t type,
                 const T* value) {
    const Id space = checked(H5Screate(H5S_SCALAR), H5Sclose, "cannot make a dataspace");
    const Id target = checked(H5Oopen(file.get(), object.c_str(), H5P_DEFAULT), H5Oclose,
                              "no object " + object);
    const Id a = checked(H5Acreate2(target.get(), name.c_str(), type, space.get(), H5P_DEFAULT,
                                    H5P_DEFAULT),
                         H5Aclose, "cannot create attribute " + name + " of " + object);
    check(H5Awrite(a.get(), type, value), "cannot write attribute " + name);
  }
};

AnalysisFile::AnalysisFile(const std::string& path, bool overwrite)
    : impl_(std::make_unique<Impl>()) {
  impl_->path = path;
  impl_->claim = std::make_unique<detail::Claim>(
      path, overwrite ? detail::Existing::replace : detail::Existing::refuse);
  impl_->temporary = impl_->claim->temporary();
  const hid_t file =
      H5Fcreate(impl_->temporary.c_str(), H5F_ACC_TRUNC, H5P_DEFAULT, H5P_DEFAULT);
  if (file < 0) throw std::runtime_error("cannot create '" + impl_->temporary + "'");
  impl_->file = Id(file, H5Fclose);
}

AnalysisFile::~AnalysisFile() {
  if (!impl_->committed) {
    impl_->matrices.clear();
    impl_->file.close();
    impl_->claim.reset();
  }
}

void AnalysisFile::write(const std::string& name, const std::vector<double>& values,
                         const About& about) {
  impl_->create_dataset(name, H5T_IEEE_F64LE, simple_space({values.size()}), values.data(),
                        H5T_NATIVE_DOUBLE, about);
}

void AnalysisFile::write(const std::string& name, const std::vector<std::int64_t>& values,
                         const About& about) {
  impl_->create_dataset(name, H5T_STD_I64LE, simple_space({values.size()}), values.data(),
                        H5T_NATIVE_INT64, about);
}

void AnalysisFile::write(const std::string& name, const std::vector<double>& values,
                         std::size_t rows, std::size_t cols, const About& about) {
  if (values.size() != rows * cols) throw std::invalid_argument(name + ": size is not rows x cols");
  impl_->create_dataset(name, H5T_IEEE_F64LE, simple_space({rows, cols}), values.data(),
                        H5T_NATIVE_DOUBLE, about);
}

void AnalysisFile::create_int_matrix(const std::string& name, std::size_t rows, std::size_t cols,
                                     const About& about) {
  const Id links = intermediate_groups();
  const Id space = simple_space({rows, cols});
  const Id dcpl = checked(H5Pcreate(H5P_DATASET_CREATE), H5Pclose, "cannot make a property list");
  if (rows > 0 && cols > 0) {
    const hsize_t chunk[2] = {1, cols};
    check(H5Pset_chunk(dcpl.get(), 2, chunk), "cannot chunk " + name);
    check(H5Pset_deflate(dcpl.get(), 1), "cannot compress " + name);
  }
  impl_->matrices[name] =
      checked(H5Dcreate2(impl_->file.get(), name.c_str(), H5T_STD_I32LE, space.get(), links.get(),
                         dcpl.get(), H5P_DEFAULT),
              H5Dclose, "cannot create " + name);
  impl_->describe(impl_->matrices[name].get(), name, about);
}

void AnalysisFile::write_row(const std::string& name, std::size_t row,
                             const std::vector<int>& values) {
  const Id& set = impl_->matrices.at(name);
  const Id file_space = checked(H5Dget_space(set.get()), H5Sclose, "cannot read " + name);
  const hsize_t start[2] = {row, 0}, count[2] = {1, values.size()};
  check(H5Sselect_hyperslab(file_space.get(), H5S_SELECT_SET, start, nullptr, count, nullptr),
        "cannot select a row of " + name);
  const Id memory = simple_space({values.size()});
  check(H5Dwrite(set.get(), H5T_NATIVE_INT, memory.get(), file_space.get(), H5P_DEFAULT,
                 values.data()),
        "cannot write a row of " + name);
}

void AnalysisFile::attribute(const std::string& object, const std::string& name, double value) {
  impl_->attribute(object, name, H5T_NATIVE_DOUBLE, &value);
}

void AnalysisFile::attribute(const std::string& object, const std::string& name,
                             std::int64_t value) {
  impl_->attribute(object, name, H5T_NATIVE_INT64, &value);
}

void AnalysisFile::attribute(const std::string& object, const std::string& name,
                             const std::string& value) {
  const Id target = checked(H5Oopen(impl_->file.get(), object.c_str(), H5P_DEFAULT), H5Oclose,
                            "no object " + object);
  impl_->string_attribute(target.get(), object, name, value);
}

namespace {

/// One attribute of `from` copied onto `to`, read and written in its own file type (so that
/// nothing is converted); variable-length strings are reclaimed after.
herr_t copy_attribute(hid_t from, const char* name, const H5A_info_t*, void* to) {
  try {
    const Id a = checked(H5Aopen(from, name, H5P_DEFAULT), H5Aclose, "cannot open attribute");
    const Id type = checked(H5Aget_type(a.get()), H5Tclose, "cannot read attribute type");
    const Id space = checked(H5Aget_space(a.get()), H5Sclose, "cannot read attribute space");
    const hssize_t count = H5Sget_simple_extent_npoints(space.get());
    const std::size_t size = H5Tget_size(type.get());
    if (count < 0 || size == 0) return -1;
    std::vector<unsigned char> buffer(std::max<std::size_t>(1, std::size_t(count) * size));
    if (H5Aread(a.get(), type.get(), buffer.data()) < 0) return -1;
    const Id copy = checked(H5Acreate2(*static_cast<hid_t*>(to), name, type.get(), space.get(),
                                       H5P_DEFAULT, H5P_DEFAULT),
                            H5Aclose, "cannot create attribute");
    const herr_t written = H5Awrite(copy.get(), type.get(), buffer.data());
    if (H5Tdetect_class(type.get(), H5T_VLEN) > 0 || H5Tis_variable_str(type.get()) > 0)
#if H5_VERSION_GE(1, 12, 0)
      H5Treclaim(type.get(), space.get(), H5P_DEFAULT, buffer.data());
#else
      H5Dvlen_reclaim(type.get(), space.get(), H5P_DEFAULT, buffer.data());
#endif
    return written < 0 ? -1 : 0;
  } catch (const detail::Problem&) {
    return -1;
  }
}

}  // namespace

void AnalysisFile::copy_root_attributes(const std::string& source, const std::string& group) {
  const hid_t opened = H5Fopen(source.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  if (opened < 0) throw std::runtime_error("cannot open '" + source + "' to copy its attributes");
  const Id from(opened, H5Fclose);
  const Id links = intermediate_groups();
  const Id to = checked(H5Gcreate2(impl_->file.get(), group.c_str(), links.get(), H5P_DEFAULT,
                                   H5P_DEFAULT),
                        H5Gclose, "cannot create " + group);
  hid_t target = to.get();
  hsize_t index = 0;
  if (H5Aiterate2(from.get(), H5_INDEX_NAME, H5_ITER_INC, &index, copy_attribute, &target) < 0)
    throw std::runtime_error("cannot copy the attributes of '" + source + "' into " + group);
}

void AnalysisFile::commit() {
  impl_->matrices.clear();
  if (!impl_->file.close()) throw std::runtime_error("cannot finish '" + impl_->temporary + "'");
  try {
    impl_->claim->publish();
  } catch (const detail::AlreadyExists&) {
    throw;
  } catch (const detail::Problem& problem) {
    throw std::runtime_error("cannot write '" + impl_->path + "': " + problem.what());
  }
  impl_->committed = true;
}

void write_text_file(const std::string& path, const std::string& text) {
  try {
    detail::write_atomically(path, [&](const std::string& temporary) {
      std::FILE* f = std::fopen(temporary.c_str(), "w");
      if (f == nullptr) detail::fail("cannot create '" + temporary + "': " + std::strerror(errno));
      const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
      if (std::fclose(f) != 0 || !written) detail::fail("cannot write '" + temporary + "'");
    });
  } catch (const detail::Problem& problem) {
    throw std::runtime_error("cannot write '" + path + "': " + problem.what());
  }
}

void write_text_file(detail::Claim& claim, const std::string& text) {
  std::FILE* f = std::fopen(claim.temporary().c_str(), "w");
  if (f == nullptr)
    throw std::runtime_error("cannot create '" + claim.temporary() + "': " + std::strerror(errno));
  const bool written = std::fwrite(text.data(), 1, text.size(), f) == text.size();
  if (std::fclose(f) != 0 || !written)
    throw std::runtime_error("cannot write '" + claim.temporary() + "'");
  try {
    claim.publish();
  } catch (const detail::AlreadyExists&) {
    throw;
  } catch (const detail::Problem& problem) {
    throw std::runtime_error(problem.what());
  }
}

}  // namespace shoal::analysis
