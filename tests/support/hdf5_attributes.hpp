#pragma once
// Reading the HDF5 attributes that the command-line tests check (host code, tests only).
#include <hdf5.h>

#include <string>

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

}  // namespace shoal::test
