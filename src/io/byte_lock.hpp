#pragma once
// Open-file-description locks (fcntl F_OFD_SETLK) on one byte of a file far past any data: the
// system drops them however the process ends. HDF5 and h5py lock with flock, which on a local
// Linux file system never meets an fcntl lock (host code only).
#include <fcntl.h>

#include <cerrno>

namespace shoal::detail {

/// The bytes the locks cover, past any file's end so that a lock on a range of data never meets
/// them, and apart, so that a run's writer lock and an output's claim never meet.
constexpr off_t writer_lock_byte = off_t{1} << 60;  // WriterLock (output_file.cpp)
constexpr off_t claim_lock_byte = writer_lock_byte + 1;  // Claim (atomic_file.cpp)

/// The request for a lock of type (F_WRLCK, F_UNLCK) on the byte at offset byte.
inline struct flock one_byte_lock(off_t byte, short type) {
  struct flock request {};
  request.l_type = type;
  request.l_whence = SEEK_SET;
  request.l_start = byte;
  request.l_len = 1;
  return request;
}

/// A file system without open-file-description locks: go on unlocked, as HDF5 does where flock
/// is missing.
inline bool locks_unsupported(int error) {
  return error == EINVAL || error == ENOLCK || error == ENOSYS;
}

}  // namespace shoal::detail
