# HDF5 files: the trajectory (writer, reader, checkpoints, the ordered file driver), outputs
# published atomically, and the XDMF sidecar for ParaView.
shoal_library(shoal_io trajectory.cpp ordered_file_driver.cpp atomic_file.cpp output_file.cpp xdmf.cpp)
target_link_libraries(shoal_io PUBLIC shoal_core PRIVATE HDF5::HDF5)
shoal_fuzzed(trajectory.cpp)
