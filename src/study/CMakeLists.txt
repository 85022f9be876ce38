# `shoal sweep`: a study's runs as child processes of this shoal, K at a time, resumably; Slurm
# job arrays; MPI where found; the study's summary.
shoal_library(shoal_study study.cpp run_folder.cpp sweep.cpp summary.cpp cost.cpp slurm.cpp sweep_mpi.cpp)
target_link_libraries(shoal_study PUBLIC shoal_config
                      PRIVATE shoal_io tomlplusplus::tomlplusplus nlohmann_json::nlohmann_json
                              HDF5::HDF5 Threads::Threads)
if(MPI_CXX_FOUND)
  target_link_libraries(shoal_study PRIVATE MPI::MPI_CXX)
  target_compile_definitions(shoal_study PRIVATE SHOAL_HAVE_MPI)
endif()
shoal_host_only(study.cpp run_folder.cpp)
