#pragma once
// An HDF5 file driver for writing trajectories that a kill -9 at any moment leaves readable: it
// holds metadata back until a flush and then writes it in an order in which every prefix is a
// valid file (see ordered_file_driver.cpp). Files stay ordinary HDF5; readers use the default
// driver.
#include <hdf5.h>

#include "shoal/io/hdf5_support.hpp"

namespace shoal::detail {

/// A file-access property list that opens or creates a file through the ordered driver.
Id ordered_file_access();

/// Tells the driver, once a file is open for writing, that the allocated space it read from the
/// superblock is on disk: blocks past its end are new.
void start_ordered_writing(hid_t file);

}  // namespace shoal::detail
