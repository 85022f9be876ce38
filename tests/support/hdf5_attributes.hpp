#pragma once
// Reading the HDF5 attributes that the command-line tests check (host code, tests only).
#include <hdf5.h>

#include <string>
#include <vector>

namespace shoal::test {

/// A string attribute of an object, or "(absent)".
inline std::string string_attribute(const std::string& file, const std::string& object,
                             const std::string& name) {
  const hid_t f = H5Fopen(file.c_str(), H5F_ACC_RDONLY, H5P_DEFAULT);
  std::string value = "(absent)";
  if (H5Aexists_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT) > 0) {
    const hid_t a = H5Aopen_by_name(f, object.c_str(), name.c_str(), H5P_DEFAULT, H5P_DEFAULT);
    const hid_t type = H5Tcopy(H5T_C_S1);
    H5Tset_size(type, H5T_VARIABLE);
    H5Tset_cset(type, H5T_CSET_UTF8);
    char* text = nullptr;
    if (H5Aread(a, type, &text) >= 0 && text != nullptr) value = text;
    H5free_memory(text);
    H5Tclose(type);
    H5Aclose(a);
  }
  H5Fclose(f);
  return value;
}

/// The names of an object's attributes, in name order.
inline std::vector<std::string> attribute_names(hid_t object) {
  std::vector<std::string> names;
  hsize_t index = 0;
  H5Aiterate2(object, H5_INDEX_NAME, H5_ITER_INC, &index,
              [](hid_t, const char* name, const H5A_info_t*, void* out) -> herr_t {
                static_cast<std::vector<std::string>*>(out)->push_back(name);
                return 0;
              },
              &names);
  return names;
}

}  // namespace shoal::test
