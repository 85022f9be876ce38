#pragma once
// Small RAII and error helpers over the HDF5 C API, shared by the trajectory code and its file
// driver (host code only).
#include <hdf5.h>

#include <stdexcept>
#include <string>
#include <utility>

namespace shoal::detail {

/// A problem found by a helper; the public function that called it adds the file and the action.
struct Problem : std::runtime_error {
  using std::runtime_error::runtime_error;
};

[[noreturn]] inline void fail(const std::string& problem) { throw Problem(problem); }


/// Owns one HDF5 identifier and closes it with the matching H5?close.
class Id {
 public:
  using Closer = herr_t (*)(hid_t);
  Id() = default;
  Id(hid_t id, Closer closer) : id_(id), closer_(closer) {}
  Id(Id&& other) noexcept
      : id_(std::exchange(other.id_, H5I_INVALID_HID)), closer_(other.closer_) {}
  Id& operator=(Id&& other) noexcept {
    if (this != &other) {
      close();
      id_ = std::exchange(other.id_, H5I_INVALID_HID);
      closer_ = other.closer_;
    }
    return *this;
  }
  Id(const Id&) = delete;
  Id& operator=(const Id&) = delete;
  ~Id() { close(); }

  hid_t get() const { return id_; }
  /// Closes now; false if HDF5 reported an error (for a file: its last writes failed).
  bool close() {
    const hid_t id = std::exchange(id_, H5I_INVALID_HID);
    return id < 0 || closer_(id) >= 0;
  }

 private:
  hid_t id_ = H5I_INVALID_HID;
  Closer closer_ = nullptr;
};

/// Wraps a freshly returned identifier, failing with `problem` if HDF5 returned an error.
inline Id checked(hid_t id, Id::Closer closer, const std::string& problem) {
  if (id < 0) fail(problem);
  return Id(id, closer);
}

inline void check(herr_t status, const std::string& problem) {
  if (status < 0) fail(problem);
}

}  // namespace shoal::detail
